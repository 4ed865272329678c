// Trajectory files (app/trajectory/trajectory_file.hpp): every kind of bad file gets its own
// error naming the file, the line and the reason; good files in any column order, with
// comments, CRLF and sign-flipped quaternions are read as written.
#include "app/trajectory/trajectory_file.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

namespace omav::trajectory {
namespace {

const std::string kHeader = "t_s,x_m,y_m,z_m,qw,qx,qy,qz\n";

// n rows at dt, moving slowly in x and yawing slowly.
std::string rows(int n, double dt = 0.01, double t0 = 0.0) {
  std::string s;
  for (int k = 0; k < n; ++k) {
    const double t = t0 + k * dt, yaw = 0.1 * t;
    char buf[200];
    std::snprintf(buf, sizeof buf, "%.10g,%.10g,0,1,%.15g,0,0,%.15g\n", t, 0.1 * t, std::cos(yaw / 2), std::sin(yaw / 2));
    s += buf;
  }
  return s;
}

// The error's text for a file that must be refused.
std::string error_of(const std::string& text) {
  try {
    parse_trajectory_text(text, "traj.csv");
  } catch (const TrajectoryFileError& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted:\n" << text.substr(0, 300);
  return "";
}

#define EXPECT_ERROR(text, where, reason)                              \
  do {                                                                 \
    const std::string msg_ = error_of(text);                           \
    EXPECT_EQ(msg_.rfind(where, 0), 0u) << msg_;                       \
    EXPECT_NE(msg_.find(reason), std::string::npos) << msg_;           \
  } while (0)

TEST(TrajectoryFile, ReadsColumnsInAnyOrderWithCommentsBlankLinesAndCrlf) {
  const std::string text =
      "# a planner's output\r\n"
      "\r\n"
      "  qz, qy ,qx,qw,z_m,y_m,x_m,t_s,vz_m_s,vy_m_s,vx_m_s\r\n"
      "0,0,0,1,1,2,3,0,0.5,0.25,0.125\r\n"
      "   # a comment between rows\n"
      "0,0,0,1,1,2,3,0.1,0.5,0.25,0.125\n"
      "0,0,0,-1,1,2,3,0.15,0.5,0.25,0.125\n"  // −q: the same rotation
      "0,0,0,1.0004,1,2,3,0.2,0.5,0.25,0.125\n"  // within the norm tolerance
      "0,0,0,1,1,2,3,0.3,0.5,0.25,0.125\n";
  const TrajectoryTable t = parse_trajectory_text(text, "traj.csv");
  ASSERT_EQ(t.samples.size(), 5u);
  EXPECT_TRUE(t.columns.velocity);
  EXPECT_FALSE(t.columns.body_rate);
  EXPECT_FALSE(t.columns.acceleration);
  EXPECT_EQ(t.lines, (std::vector<int>{4, 6, 7, 8, 9}));
  EXPECT_EQ(t.samples[1].t_s, 0.1);
  EXPECT_EQ(t.samples[1].p_W_m, Vec3(3, 2, 1));
  EXPECT_EQ(t.samples[1].v_W_m_s, Vec3(0.125, 0.25, 0.5));
  EXPECT_EQ(t.samples[2].q_WB.w(), -1.0);
  EXPECT_NEAR(t.samples[3].q_WB.norm(), 1.0, 1e-15) << "normalised";
  auto tr = std::make_unique<SampledTrajectory>();
  assign_table(t, *tr);
  EXPECT_NEAR(tr->end_s(), 0.3, 1e-15);
}

TEST(TrajectoryFile, ReadsAFileStartingWithAUtf8ByteOrderMark) {
  // Spreadsheets write "\xEF\xBB\xBF" before the header; without stripping it the first
  // column reads as an unknown column whose name prints like 't_s'.
  const TrajectoryTable t = parse_trajectory_text("\xEF\xBB\xBF" + kHeader + rows(5), "traj.csv");
  EXPECT_EQ(t.samples.size(), 5u);
  EXPECT_EQ(t.lines.front(), 2);
  EXPECT_ERROR("\xEF\xBB\xBFt_s,x_m,y_m,z_m,qw,qx,qy\n", "traj.csv:1: ", "missing required column 'qz'");
  // Only at the very start: elsewhere it is an unknown column.
  EXPECT_ERROR("# c\n\xEF\xBB\xBF" + kHeader, "traj.csv:2: ", "unknown column");
  // UTF-16 (a Windows editor's "Unicode"): said as such, not as a column name full of NULs.
  const std::string utf16le("\xFF\xFEt\0_\0s\0", 8);
  EXPECT_ERROR(utf16le, "traj.csv:1: ", "the file is UTF-16 text");
}

TEST(TrajectoryFile, CrOnlyLineEndsAreNamedAsSuch) {
  // Without the check the whole file is one line and the error quotes a column name with
  // CRs in it ("unknown column 'qz\r0,...'"), which a terminal prints garbled.
  std::string text = kHeader + rows(5);
  for (char& c : text)
    if (c == '\n') c = '\r';
  EXPECT_ERROR(text, "traj.csv:1: ", "a carriage return (CR) inside the line, expected LF or CRLF");
  EXPECT_ERROR(kHeader + "0,0,0,1\r,1,0,0,0\n", "traj.csv:2: ", "carriage return (CR) inside the line");
}

TEST(TrajectoryFile, HeaderErrorsNameTheColumn) {
  EXPECT_ERROR("", "traj.csv: ", "no header row");  // an empty file: no line to name
  EXPECT_ERROR("# only a comment\n", "traj.csv:1: ", "no header row");
  EXPECT_ERROR(rows(6), "traj.csv:1: ", "expected a header row naming the columns");
  EXPECT_ERROR("t_s,x_m,y_m,z_m,qw,qx,qy,qz,yaw_rad\n" + rows(6), "traj.csv:1: ", "unknown column 'yaw_rad' (column 9)");
  EXPECT_ERROR("t_s,x_m,y_m,z_m,qw,qx,qy,qz,x_m\n", "traj.csv:1: ", "duplicate column 'x_m' (columns 2 and 9)");
  EXPECT_ERROR("t_s,x_m,y_m,z_m,qx,qy,qz\n", "traj.csv:1: ", "missing required column 'qw'");
  EXPECT_ERROR("t_s,x_m,y_m,z_m,qw,qx,qy,qz,wx_rad_s,wz_rad_s\n", "traj.csv:1: ",
               "incomplete column group: missing 'wy_rad_s'");
  EXPECT_ERROR("t_s,x_m,,z_m,qw,qx,qy,qz\n", "traj.csv:1: ", "unknown column '' (column 3)");
}

TEST(TrajectoryFile, RowErrorsNameTheLineAndTheReason) {
  EXPECT_ERROR(kHeader + rows(3) + "0.03,0,0,1,1,0,0\n", "traj.csv:5: ", "7 fields, expected 8");
  EXPECT_ERROR(kHeader + rows(3) + "0.03,0,0,1,1,0,0,0,\n", "traj.csv:5: ", "9 fields, expected 8");
  EXPECT_ERROR(kHeader + rows(2) + "0.02,0,abc,1,1,0,0,0\n", "traj.csv:4: ", "column 'y_m': 'abc' is not a number");
  EXPECT_ERROR(kHeader + rows(2) + "0.02,0,0,1,1,0,0,\n", "traj.csv:4: ", "column 'qz': '' is not a number");
  EXPECT_ERROR(kHeader + rows(2) + "0.02,0,0,1,1,0,0,0 0\n", "traj.csv:4: ", "'0 0' is not a number");
  EXPECT_ERROR(kHeader + rows(2) + "0.02,nan,0,1,1,0,0,0\n", "traj.csv:4: ", "column 'x_m': 'nan' is not finite");
  EXPECT_ERROR(kHeader + rows(2) + "0.02,0,0,inf,1,0,0,0\n", "traj.csv:4: ", "column 'z_m': 'inf' is not finite");
  EXPECT_ERROR(kHeader + rows(2) + "0.02,0,0,1e999,1,0,0,0\n", "traj.csv:4: ", "'1e999' is not finite");
}

TEST(TrajectoryFile, TimeErrors) {
  EXPECT_ERROR(kHeader + rows(6, 0.01, 0.5), "traj.csv:2: ", "the first time is 0.5 s, expected 0");
  EXPECT_ERROR(kHeader + rows(3) + "0.02,0,0,1,1,0,0,0\n", "traj.csv:5: ",
               "repeated time 0.02 s, as the previous row (line 4)");
  EXPECT_ERROR(kHeader + rows(3) + "0.015,0,0,1,1,0,0,0\n", "traj.csv:5: ",
               "time 0.015 s is before the previous row's 0.02 s (line 4)");
  EXPECT_ERROR(kHeader + rows(3) + "0.1200001,0,0,1,1,0,0,0\n", "traj.csv:5: ",
               "spacing 0.1000001 s after the previous row (line 4), expected at most 0.1 s");
  // Exactly 0.1 s is allowed (the format's maximum).
  EXPECT_NO_THROW(parse_trajectory_text(kHeader + rows(6, 0.1), "traj.csv"));
}

TEST(TrajectoryFile, QuaternionErrors) {
  EXPECT_ERROR(kHeader + rows(3) + "0.03,0,0,1,1.0011,0,0,0\n", "traj.csv:5: ",
               "quaternion (qw, qx, qy, qz) has norm 1.0011, expected 1 within 0.001");
  EXPECT_ERROR(kHeader + rows(3) + "0.03,0,0,1,0,0,0,0\n", "traj.csv:5: ", "has norm 0,");
  // 40° of roll in one row (the rows before yaw by 0.1 rad/s).
  EXPECT_ERROR(kHeader + rows(3) + "0.03,0,0,1,0.9396926,0.3420201,0,0\n", "traj.csv:5: ",
               "rotation of 40 deg from the previous row (line 4), expected at most 36 deg");
}

TEST(TrajectoryFile, CountErrors) {
  EXPECT_ERROR(kHeader + rows(4), "traj.csv:5: ", "4 data rows, expected at least 5");
  EXPECT_NO_THROW(parse_trajectory_text(kHeader + rows(5), "traj.csv"));
  const int cap = static_cast<int>(SampledTrajectory::kCapacity);
  EXPECT_NO_THROW(parse_trajectory_text(kHeader + rows(cap), "traj.csv"));
  EXPECT_ERROR(kHeader + rows(cap + 1), "traj.csv:" + std::to_string(cap + 2) + ": ",
               "more than 8192 data rows (the fixed capacity");
}

TEST(TrajectoryFile, FileErrorsNameThePath) {
  try {
    read_trajectory_file("/nonexistent/fig8.csv");
    FAIL();
  } catch (const TrajectoryFileError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/fig8.csv: cannot open the file");
  }
  const std::string path = std::string(OMAV_BINARY_DIR) + "/trajectory_file_test.csv";
  {
    std::ofstream f(path);
    f << kHeader << rows(3) << "0.03,0,0,1,1,0,0,0,7\n";
  }
  try {
    read_trajectory_file(path);
    FAIL();
  } catch (const TrajectoryFileError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.line(), 5);
    EXPECT_EQ(std::string(e.what()), path + ":5: 9 fields, expected 8 (one per header column)");
  }
}

}  // namespace
}  // namespace omav::trajectory
