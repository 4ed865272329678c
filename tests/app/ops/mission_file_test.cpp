// Mission files (app/ops/mission_file.hpp): timed commands, comments, each error with its
// file and line.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "app/ops/mission_file.hpp"
#include "tests/support/alloc_counter.hpp"

namespace ops = omav::ops;
namespace fs = std::filesystem;
using omav::flight::OperatorVerb;

namespace {

struct MissionDir {
  fs::path dir;
  MissionDir() {
    char tmpl[] = "/tmp/omav_mission_test_XXXXXX";
    dir = ::mkdtemp(tmpl);
    std::ofstream(dir / "fig8.csv") << "t_s,x_m,y_m,z_m,qw,qx,qy,qz\n";
    fs::create_directories(dir / "traj");
    std::ofstream(dir / "traj" / "line.csv") << "t_s,x_m,y_m,z_m,qw,qx,qy,qz\n";
  }
  ~MissionDir() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  }
};

// Expects a MissionError at `line` whose message is "FILE:LINE: ..." and contains `text`.
void expect_error(const std::string& text_of_file, int line, const std::string& text) {
  const MissionDir d;
  const std::string path = d.write("m.mission", text_of_file);
  try {
    ops::load_mission(path);
    ADD_FAILURE() << "no error for: " << text_of_file;
  } catch (const ops::MissionError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.line(), line) << e.what();
    const std::string where = line > 0 ? path + ":" + std::to_string(line) + ": " : path + ": ";
    EXPECT_EQ(std::string(e.what()).rfind(where, 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(MissionFile, TimedCommandsWithCommentsAndBlankLines) {
  const MissionDir d;
  const std::string path = d.write("fly.mission",
                                   "# arm, climb, fly the figure eight, land\n"
                                   "\n"
                                   "0     arm\n"
                                   "1.0   takeoff 1.0   # 1 m above the start\n"
                                   "   \t\n"
                                   "5     track fig8.csv\n"
                                   "5     goto 0 0 1 1.5707963\n"
                                   "40.5  land\r\n");
  const auto m = ops::load_mission(path);
  ASSERT_EQ(m.size(), 5u);
  EXPECT_EQ(m[0].t_s, 0.0);
  EXPECT_EQ(m[0].command.verb, OperatorVerb::kArm);
  EXPECT_EQ(m[0].line, 3);
  EXPECT_EQ(m[0].command.id, 3u);
  EXPECT_EQ(m[1].t_s, 1.0);
  EXPECT_EQ(m[1].command.verb, OperatorVerb::kTakeoff);
  EXPECT_EQ(m[1].command.takeoff_height_m, 1.0);
  EXPECT_EQ(m[2].command.verb, OperatorVerb::kTrack);
  EXPECT_EQ(std::string(m[2].command.track_file), (d.dir / "fig8.csv").string());  // relative to the mission
  EXPECT_EQ(m[3].t_s, 5.0);  // equal times: file order
  EXPECT_EQ(m[3].command.verb, OperatorVerb::kGoto);
  EXPECT_EQ(m[4].t_s, 40.5);
  EXPECT_EQ(m[4].command.verb, OperatorVerb::kLand);
  EXPECT_EQ(m[4].line, 8);
}

// Review (h/rev2): files written on Windows: a UTF-8 byte order mark before the first time and
// CRLF line ends, no newline after the last line.
TEST(MissionFile, ByteOrderMarkAndCrlfFromWindowsEditors) {
  const auto m = ops::parse_mission("\xEF\xBB\xBF" "0 arm\r\n1 takeoff 1.5\r\n2 land # down\r\n3 disarm", "/tmp/w.mission");
  ASSERT_EQ(m.size(), 4u);
  EXPECT_EQ(m[0].t_s, 0.0);
  EXPECT_EQ(m[0].command.verb, OperatorVerb::kArm);
  EXPECT_EQ(m[1].command.takeoff_height_m, 1.5);
  EXPECT_EQ(m[2].command.verb, OperatorVerb::kLand);
  EXPECT_EQ(m[3].command.verb, OperatorVerb::kDisarm);
  EXPECT_EQ(m[3].line, 4);
  // Only at the start of the file: elsewhere the bytes are not a time.
  expect_error("0 arm\n\xEF\xBB\xBF" "1 land\n", 2, "expected 'T_S COMMAND [ARGS]'");
}

// Review (h/rev2): times that differ beyond the 6th digit are named as typed.
TEST(MissionFile, DecreasingTimesAreNamedAsTyped) {
  expect_error("0 arm\n1.0000002 takeoff\n1.0000001 land\n", 3,
               "time 1.0000001 s is before 1.0000002 s of line 2 (times must be non-decreasing)");
}

TEST(MissionFile, TrackPathsResolveAgainstTheMissionFolderNotTheWorkingDirectory) {
  const MissionDir d;
  const std::string path = d.write("sub.mission", "0 arm\n1 track traj/line.csv\n2 track ./traj/../fig8.csv\n3 track " +
                                                      (d.dir / "fig8.csv").string() + "\n");
  const fs::path cwd = fs::current_path();
  fs::current_path("/");
  const auto m = ops::load_mission(path);
  fs::current_path(cwd);
  ASSERT_EQ(m.size(), 4u);
  EXPECT_EQ(std::string(m[1].command.track_file), (d.dir / "traj" / "line.csv").string());
  EXPECT_EQ(std::string(m[2].command.track_file), (d.dir / "fig8.csv").string());
  EXPECT_EQ(std::string(m[3].command.track_file), (d.dir / "fig8.csv").string());
}

TEST(MissionFile, TimeErrorsNameFileAndLine) {
  expect_error("0 arm\n-1 takeoff\n", 2, "time -1 s is negative (expected >= 0)");
  expect_error("0 arm\n5 takeoff\n\n# c\n4 land\n", 5,
               "time 4 s is before 5 s of line 2 (times must be non-decreasing)");
  expect_error("0 arm\ninf land\n", 2, "time 'inf' is not finite");
  expect_error("0 arm\nnan land\n", 2, "time 'nan' is not finite");
  expect_error("arm\n", 1, "expected 'T_S COMMAND [ARGS]' with T_S a time in seconds, got 'arm'");
  expect_error("0 arm\n1s takeoff\n", 2, "got '1s'");
  expect_error("0 arm\n3\n", 2, "no command after the time 3 s");
  expect_error("0 arm\n3   # only a comment after the time\n", 2, "no command after the time 3 s");
}

TEST(MissionFile, CommandErrorsAreTheGrammarsNamedWithFileAndLine) {
  expect_error("0 arm\n1 fly\n", 2, "unknown command 'fly'");
  expect_error("0 arm\n1 takeoff 1 2\n", 2, "takeoff: expected 0 or 1 argument");
  expect_error("0 arm\n1 goto 1 x 3\n", 2, "goto: argument 2 (Y_M) 'x' is not a number");
  expect_error("0 arm\n1 goto 1 nan 3\n", 2, "'nan' is not finite");
  expect_error("0 arm\n1 goto 1 2 3 0.9 0 0 0\n", 2, "has norm 0.9, expected a unit quaternion");
  expect_error("0 arm\n1 status\n", 2, "status is not a mission command");
  expect_error("0 arm\n1 track " + std::string(200, 'p') + "\n", 2, "track: FILE is 200 bytes long, at most 191 fit");
}

TEST(MissionFile, TrackFileMustExistAndItsResolvedPathFit) {
  expect_error("0 arm\n1 track missing.csv\n", 2, "track: missing.csv: no such file (resolved to /tmp/omav_mission_test_");
  expect_error("0 arm\n1 track traj\n", 2, "track: traj: no such file");  // a folder is not a trajectory
  // 185 bytes typed, > 191 once joined to the mission folder (/tmp/omav_mission_test_XXXXXX/).
  expect_error("0 arm\n1 track " + std::string(185, 'q') + "\n", 2, "track: the resolved path /tmp/");
}

TEST(MissionFile, FileLevelErrorsAndLimits) {
  expect_error("# nothing to do\n\n", 0, "no command (a mission has at least one 'T_S COMMAND' line)");
  expect_error("0 arm\n0 " + std::string(600, 'x') + "\n", 2, "line is 602 bytes long, at most 512");
  std::string many;
  for (std::size_t i = 0; i <= ops::kMaxMissionCommands; ++i) many += std::to_string(i) + " hold\n";
  expect_error(many, static_cast<int>(ops::kMaxMissionCommands) + 1, "more than 1024 commands");
  try {
    ops::load_mission("/tmp/omav_no_such_mission.txt");
    ADD_FAILURE() << "no error";
  } catch (const ops::MissionError& e) {
    EXPECT_EQ(std::string(e.what()), "/tmp/omav_no_such_mission.txt: cannot read: no such regular file");
    EXPECT_EQ(e.line(), 0);
  }
}

TEST(MissionCursor, IssuesEachCommandOnceWhenItsTimeComesWithoutHeap) {
  const auto m = ops::parse_mission("0 arm\n1 takeoff\n1 hold\n2.5 land\n", "/tmp/x.mission");
  ops::MissionCursor cur(m);
  const omav::test::HeapGuard heap;
  EXPECT_EQ(cur.next_due(0.0)->command.verb, OperatorVerb::kArm);
  EXPECT_EQ(cur.next_due(0.0), nullptr);
  EXPECT_EQ(cur.next_due(0.999), nullptr);
  EXPECT_EQ(cur.next_due(1.0)->command.verb, OperatorVerb::kTakeoff);  // equal times: file order
  EXPECT_EQ(cur.next_due(1.0)->command.verb, OperatorVerb::kHold);
  EXPECT_EQ(cur.next_due(1.0), nullptr);
  EXPECT_FALSE(cur.done());
  const auto* last = cur.next_due(10.0);  // a late clock still gets it, once
  ASSERT_NE(last, nullptr);
  EXPECT_EQ(last->command.verb, OperatorVerb::kLand);
  EXPECT_EQ(last->line, 4);
  EXPECT_EQ(cur.next_due(100.0), nullptr);
  EXPECT_TRUE(cur.done());
  EXPECT_EQ(cur.issued(), 4u);
  EXPECT_EQ(heap.count(), 0u);
}
