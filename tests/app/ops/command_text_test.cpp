// The operator command grammar (app/ops/command_text.hpp): each verb, each error, the reply
// text and the stable names.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "app/ops/command_text.hpp"

using omav::Quat;
using omav::Vec3;
using omav::flight::CommandRefusal;
using omav::flight::CommandReply;
using omav::flight::OperatorCommand;
using omav::flight::OperatorVerb;
using GotoAttitude = omav::flight::OperatorCommand::GotoAttitude;
namespace ops = omav::ops;

namespace {

OperatorCommand ok(const std::string& line) {
  const auto p = ops::parse_command(line);
  EXPECT_TRUE(p.ok()) << line << ": " << p.message;
  return p.command;
}

// Expects the error kind and that the message contains `text`.
void bad(const std::string& line, ops::CommandTextError kind, const std::string& text) {
  const auto p = ops::parse_command(line);
  EXPECT_EQ(p.error, kind) << line << ": " << p.message;
  EXPECT_NE(p.message.find(text), std::string::npos) << line << ": " << p.message;
  EXPECT_EQ(p.command.verb, OperatorVerb::kNone) << line;
}

}  // namespace

TEST(CommandText, WordsWithoutArgumentsParseToTheirVerb) {
  EXPECT_EQ(ok("arm").verb, OperatorVerb::kArm);
  EXPECT_EQ(ok("disarm").verb, OperatorVerb::kDisarm);
  EXPECT_EQ(ok("land").verb, OperatorVerb::kLand);
  EXPECT_EQ(ok("hold").verb, OperatorVerb::kHold);
  EXPECT_EQ(ok("kill").verb, OperatorVerb::kKill);
  EXPECT_EQ(ok("status").verb, OperatorVerb::kStatus);
  EXPECT_EQ(ok("  \tkill \r\n").verb, OperatorVerb::kKill);  // blanks, CR LF
  const OperatorCommand c = ok("arm");
  EXPECT_EQ(c.id, 0u);
  EXPECT_EQ(c.track_slot, -1);
}

TEST(CommandText, TakeoffHeightIsOptionalAndPositive) {
  EXPECT_TRUE(std::isnan(ok("takeoff").takeoff_height_m));  // NaN = the configured default
  EXPECT_EQ(ok("takeoff 1.5").takeoff_height_m, 1.5);
  EXPECT_EQ(ok("takeoff +2").takeoff_height_m, 2.0);
  EXPECT_EQ(ok("takeoff 25e-1").takeoff_height_m, 2.5);
  bad("takeoff 0", ops::CommandTextError::kOutOfRange, "takeoff: Z_M must be > 0 m (height above the start pose), got 0");
  bad("takeoff -1", ops::CommandTextError::kOutOfRange, "got -1");
  bad("takeoff 1 2", ops::CommandTextError::kArgumentCount,
      "takeoff: expected 0 or 1 argument (usage: takeoff [Z_M]), got 2");
}

TEST(CommandText, GotoTakesPositionAndOptionallyYawOrQuaternion) {
  OperatorCommand c = ok("goto 1 -2.5 3");
  EXPECT_EQ(c.verb, OperatorVerb::kGoto);
  EXPECT_EQ(c.goto_p_W_m, Vec3(1.0, -2.5, 3.0));
  EXPECT_EQ(c.goto_attitude, GotoAttitude::kKeep);

  c = ok("goto 0 0 1 1.5707963267948966");
  EXPECT_EQ(c.goto_attitude, GotoAttitude::kYaw);
  EXPECT_EQ(c.goto_yaw_rad, M_PI / 2);

  c = ok("goto 0 0 1 0.7071 0 0 0.7071");  // 90° yaw typed with 4 decimals: normalised
  EXPECT_EQ(c.goto_attitude, GotoAttitude::kQuaternion);
  EXPECT_NEAR(c.goto_q_WB.norm(), 1.0, 1e-15);
  EXPECT_NEAR(c.goto_q_WB.w(), std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(c.goto_q_WB.z(), std::sqrt(0.5), 1e-15);
  EXPECT_EQ(c.goto_q_WB.x(), 0.0);

  // Just inside the tolerance: accepted and normalised; just outside: refused, norm named.
  c = ok("goto 0 0 1 1.0009 0 0 0");
  EXPECT_EQ(c.goto_q_WB.w(), 1.0);
  bad("goto 0 0 1 1.0011 0 0 0", ops::CommandTextError::kNotUnitQuaternion,
      "goto: quaternion QW QX QY QZ has norm 1.0011, expected a unit quaternion (norm 1 within 0.001");
  bad("goto 0 0 1 0.5 0.5 0.5 0", ops::CommandTextError::kNotUnitQuaternion, "norm 0.866025");
  bad("goto 0 0 1 0 0 0 0", ops::CommandTextError::kNotUnitQuaternion, "norm 0,");
}

TEST(CommandText, GotoArgumentCountsOtherThan3Or4Or7AreRefused) {
  for (const char* line : {"goto", "goto 1", "goto 1 2", "goto 1 2 3 4 5", "goto 1 2 3 4 5 6", "goto 1 2 3 4 5 6 7 8"})
    bad(line, ops::CommandTextError::kArgumentCount,
        "goto: expected 3, 4 or 7 numbers (usage: goto X_M Y_M Z_M [YAW_RAD | QW QX QY QZ]), got");
  bad("goto 1 2", ops::CommandTextError::kArgumentCount, "got 2");
}

TEST(CommandText, NonNumericAndNonFiniteArgumentsNameTheirPosition) {
  bad("goto 1 abc 3", ops::CommandTextError::kNotANumber,
      "goto: argument 2 (Y_M) 'abc' is not a number (usage: goto X_M Y_M Z_M [YAW_RAD | QW QX QY QZ])");
  bad("goto 1 2 3m", ops::CommandTextError::kNotANumber, "argument 3 (Z_M) '3m'");
  bad("goto 1,5 2 3", ops::CommandTextError::kNotANumber, "argument 1 (X_M) '1,5'");
  bad("goto 0x10 2 3", ops::CommandTextError::kNotANumber, "'0x10'");
  bad("goto +-1 2 3", ops::CommandTextError::kNotANumber, "'+-1'");
  bad("goto 1 2 3 yaw", ops::CommandTextError::kNotANumber, "argument 4 (YAW_RAD) 'yaw'");
  bad("goto 1 2 3 1 0 0 x", ops::CommandTextError::kNotANumber, "argument 7 (QZ) 'x'");
  bad("takeoff high", ops::CommandTextError::kNotANumber, "takeoff: argument 1 (Z_M) 'high' is not a number");
  bad("goto inf 2 3", ops::CommandTextError::kNotFinite, "goto: argument 1 (X_M) 'inf' is not finite");
  bad("goto 1 nan 3", ops::CommandTextError::kNotFinite, "argument 2 (Y_M) 'nan' is not finite");
  bad("goto 1 2 1e999", ops::CommandTextError::kNotANumber, "'1e999'");  // out of double range
  // Review (h/rev2): the message says why, not "is not a number".
  bad("goto 1 2 1e400", ops::CommandTextError::kNotANumber,
      "argument 3 (Z_M) '1e400' is beyond the range of a double");
  bad("takeoff 1e-400", ops::CommandTextError::kNotANumber, "'1e-400' is beyond the range of a double");
  bad("goto 1 2 0x10", ops::CommandTextError::kNotANumber, "'0x10' is not a number");
  bad("takeoff -inf", ops::CommandTextError::kNotFinite, "'-inf' is not finite");
}

TEST(CommandText, TrackTakesOneFileWithinTheStructsCapacity) {
  OperatorCommand c = ok("track /data/fig8.csv");
  EXPECT_EQ(c.verb, OperatorVerb::kTrack);
  EXPECT_STREQ(c.track_file, "/data/fig8.csv");
  EXPECT_EQ(c.track_slot, -1);
  const std::string longest(ops::kMaxTrackFileBytes, 'f');
  EXPECT_EQ(ops::kMaxTrackFileBytes, 191u);
  EXPECT_EQ(std::string(ok("track " + longest).track_file), longest);
  bad("track " + longest + "g", ops::CommandTextError::kPathTooLong, "track: FILE is 192 bytes long, at most 191 fit");
  bad("track", ops::CommandTextError::kArgumentCount, "track: expected 1 argument (usage: track FILE), got 0");
  bad("track a b", ops::CommandTextError::kArgumentCount, "got 2");
  // Review (h/rev2): a path with a blank is two words; the message says why.
  bad("track my fig8.csv", ops::CommandTextError::kArgumentCount,
      "got 2 (FILE is one word: a path with spaces or tabs cannot be given)");
}

// Review (h/rev2): the longest canonical lines (what omav_ctl sends) fit 256 bytes, the lower
// bound of operator.max_line_bytes: a 191-byte track path and a goto of seven 24-character
// numbers (sign, 17 digits, point, 3-digit negative exponent).
TEST(CommandText, LongestCanonicalLinesFitTheSmallestAllowedRequestLine) {
  const std::string track = ops::command_text(ok("track /" + std::string(ops::kMaxTrackFileBytes - 1, 'f')));
  EXPECT_EQ(track.size(), 6u + 191u);
  OperatorCommand g = ok("goto -1.2345678901234567e-300 -1.2345678901234567e-300 -1.2345678901234567e-300 "
                         "-0.5 -0.5 -0.5 -0.5");
  const double w = -1.2345678901234567e-300;  // "%.17g" at its widest: 24 characters
  g.goto_q_WB = Quat(w, w, w, w);              // (command_text does not check the norm)
  const std::string go = ops::command_text(g);
  EXPECT_EQ(go.size(), 4u + 7u * (1u + 24u)) << go;
  EXPECT_LE(track.size(), 256u);
  EXPECT_LE(go.size(), 256u);
}

TEST(CommandText, VerbsTakingNoArgumentRefuseAny) {
  for (const char* v : {"arm", "disarm", "land", "hold", "kill", "status"})
    bad(std::string(v) + " now", ops::CommandTextError::kArgumentCount,
        std::string(v) + ": expected no argument (usage: " + v + "), got 1");
}

TEST(CommandText, UnknownEmptyAndControlCharactersAreRefused) {
  bad("fly", ops::CommandTextError::kUnknownVerb,
      "unknown command 'fly' (expected one of: arm, disarm, takeoff, land, hold, goto, track, kill, status)");
  bad("ARM", ops::CommandTextError::kUnknownVerb, "unknown command 'ARM' (commands are lower case: arm)");
  bad("", ops::CommandTextError::kEmpty, "empty command (expected one of: arm,");
  bad(" \t ", ops::CommandTextError::kEmpty, "empty command");
  bad(std::string("arm\0", 4), ops::CommandTextError::kControlCharacter, "control character 0x00 at byte 4");
  bad("ar\x1bm", ops::CommandTextError::kControlCharacter, "control character 0x1B at byte 3");
  bad("arm\nkill", ops::CommandTextError::kControlCharacter, "0x0A");  // two lines are not one command
}

TEST(CommandText, ParseErrorsMapToWireReasons) {
  using E = ops::CommandTextError;
  for (E e : {E::kEmpty, E::kUnknownVerb, E::kArgumentCount, E::kNotANumber, E::kControlCharacter})
    EXPECT_STREQ(ops::wire_reason(e), "malformed") << ops::to_string(e);
  for (E e : {E::kNotFinite, E::kOutOfRange, E::kNotUnitQuaternion, E::kPathTooLong})
    EXPECT_STREQ(ops::wire_reason(e), "bad_argument") << ops::to_string(e);
}

TEST(CommandText, CanonicalTextParsesBackToTheSameCommand) {
  for (const char* line : {"arm", "disarm", "takeoff", "takeoff 0.1", "land", "hold", "goto 1 2 3",
                           "goto -0.1 1e-3 7 -3.0000001", "goto 1 2 3 0.5 0.5 0.5 0.5", "goto 1 2 3 0.70710 0 0 -0.70712",
                           "track /x/y.csv", "kill", "status"}) {
    const OperatorCommand a = ok(line);
    const std::string text = ops::command_text(a);
    const OperatorCommand b = ok(text);
    EXPECT_EQ(b.verb, a.verb) << line << " -> " << text;
    EXPECT_TRUE((std::isnan(a.takeoff_height_m) && std::isnan(b.takeoff_height_m)) ||
                a.takeoff_height_m == b.takeoff_height_m) << text;
    EXPECT_EQ(b.goto_p_W_m, a.goto_p_W_m) << text;
    EXPECT_EQ(b.goto_attitude, a.goto_attitude) << text;
    EXPECT_EQ(b.goto_yaw_rad, a.goto_yaw_rad) << text;
    EXPECT_NEAR(b.goto_q_WB.angularDistance(a.goto_q_WB), 0.0, 1e-12) << text;
    EXPECT_STREQ(b.track_file, a.track_file) << text;
  }
  EXPECT_EQ(ops::command_text(ok("goto 1 2 3 0.5")), "goto 1 2 3 0.5");
  EXPECT_EQ(ops::command_text(ok("takeoff")), "takeoff");
}

TEST(CommandText, NamesAreStableAndRoundTrip) {
  const std::pair<OperatorVerb, const char*> verbs[] = {
      {OperatorVerb::kArm, "arm"},   {OperatorVerb::kDisarm, "disarm"}, {OperatorVerb::kTakeoff, "takeoff"},
      {OperatorVerb::kLand, "land"}, {OperatorVerb::kHold, "hold"},     {OperatorVerb::kGoto, "goto"},
      {OperatorVerb::kTrack, "track"}, {OperatorVerb::kKill, "kill"},   {OperatorVerb::kStatus, "status"}};
  for (const auto& [v, name] : verbs) {
    EXPECT_STREQ(ops::to_string(v), name);
    OperatorVerb back{};
    EXPECT_TRUE(ops::verb_from_string(name, &back));
    EXPECT_EQ(back, v);
  }
  EXPECT_STREQ(ops::to_string(OperatorVerb::kNone), "none");
  const std::pair<CommandRefusal, const char*> refusals[] = {
      {CommandRefusal::kNone, "none"},
      {CommandRefusal::kInvalidInMode, "invalid_in_mode"},
      {CommandRefusal::kPrearmFailed, "prearm_failed"},
      {CommandRefusal::kBadArgument, "bad_argument"},
      {CommandRefusal::kBusy, "busy"},
      {CommandRefusal::kInfeasible, "infeasible"}};
  for (const auto& [r, name] : refusals) {
    EXPECT_STREQ(ops::to_string(r), name);
    CommandRefusal back{};
    EXPECT_TRUE(ops::refusal_from_string(name, &back));
    EXPECT_EQ(back, r);
  }
  OperatorVerb v{};
  EXPECT_FALSE(ops::verb_from_string("Arm", &v));
  EXPECT_STREQ(ops::to_string(GotoAttitude::kKeep), "keep");
  EXPECT_STREQ(ops::to_string(GotoAttitude::kYaw), "yaw");
  EXPECT_STREQ(ops::to_string(GotoAttitude::kQuaternion), "quaternion");
  EXPECT_STREQ(ops::to_string(ops::CommandTextError::kNotUnitQuaternion), "not_unit_quaternion");
}

TEST(CommandText, ReplyTextSaysAcceptedOrRefusedWithReasonName) {
  CommandReply r;
  r.id = 7;
  r.verb = OperatorVerb::kTakeoff;
  EXPECT_EQ(ops::reply_text(r), "accepted takeoff id=7");
  std::snprintf(r.detail, sizeof r.detail, "climbing to 1.0 m");
  EXPECT_EQ(ops::reply_text(r), "accepted takeoff id=7: climbing to 1.0 m");

  r.refusal = CommandRefusal::kInvalidInMode;
  std::snprintf(r.detail, sizeof r.detail, "takeoff needs mode armed, mode is disarmed");
  EXPECT_EQ(ops::reply_text(r), "refused: invalid_in_mode: takeoff needs mode armed, mode is disarmed");
  r.refusal = CommandRefusal::kPrearmFailed;
  r.prearm_failures = 0x5;
  std::snprintf(r.detail, sizeof r.detail, "state_fresh, at_rest");
  EXPECT_EQ(ops::reply_text(r), "refused: prearm_failed: state_fresh, at_rest (prearm_failures=0x5)");
  r.prearm_failures = 0;
  r.detail[0] = '\0';
  r.refusal = CommandRefusal::kBusy;
  EXPECT_EQ(ops::reply_text(r), "refused: busy: a command is still being processed");
  // A detail filling the whole array without its NUL is cut at the array, not read beyond.
  r.refusal = CommandRefusal::kInfeasible;
  std::fill(std::begin(r.detail), std::end(r.detail), 'x');
  EXPECT_EQ(ops::reply_text(r), "refused: infeasible: " + std::string(sizeof r.detail, 'x'));
}

TEST(CommandText, ClassifyReplyReadsTheFirstLine) {
  EXPECT_EQ(ops::classify_reply("accepted arm id=1").kind, ops::ReplyKind::kAccepted);
  const auto r = ops::classify_reply("refused: invalid_in_mode: no");
  EXPECT_EQ(r.kind, ops::ReplyKind::kRefused);
  EXPECT_EQ(r.reason, "invalid_in_mode");
  EXPECT_EQ(ops::classify_reply("refused: line_too_long: x").reason, "line_too_long");
  EXPECT_EQ(ops::classify_reply("refused: no reason given").kind, ops::ReplyKind::kNotAReply);
  EXPECT_EQ(ops::classify_reply("HTTP/1.1 200 OK").kind, ops::ReplyKind::kNotAReply);
  EXPECT_EQ(ops::classify_reply("").kind, ops::ReplyKind::kNotAReply);
  EXPECT_EQ(ops::classify_reply("accepted").kind, ops::ReplyKind::kNotAReply);
}
