// Command-line tests of `tcpcal serve`, `tcpcal capture` and `tcpcal plan --capture socket`
// as a user meets them without cameras (the cameras and the robot link run end to end in
// capture/live_cell_test.cc, against Aravis's fake GigE Vision cameras).
#include <gtest/gtest.h>

#include <string>

#include "cli_test_support.h"

namespace tcpcal::cli::testing {
namespace {

TEST(ServeCli, ACameraThatIsNotFoundIsBadInputNamingItAndWhatAravisSees) {
  const std::filesystem::path dir = ScratchDir("serve_no_camera");
  const Result r = Tcpcal(
      "serve --left 127.0.0.250 --right no-such-serial --preset paper-2015 "
      "--out " +
      (dir / "run").string());
  EXPECT_EQ(r.exit_code, 2) << Describe(r);
  EXPECT_NE(r.err.find("left camera '127.0.0.250' not found"), std::string::npos) << Describe(r);
  EXPECT_NE(r.err.find("Aravis sees"), std::string::npos) << Describe(r);
}

TEST(ServeCli, BadFlags) {
  const std::filesystem::path dir = ScratchDir("serve_flags");
  const std::string out = " --out " + (dir / "run").string();
  Result r = Tcpcal("serve --left 10.0.0.1 --right 10.0.0.1 --preset paper-2015" + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--left and --right name the same camera: 10.0.0.1"), std::string::npos)
      << Describe(r);
  r = Tcpcal("serve --left 10.0.0.1 --right 10.0.0.2" + out);
  EXPECT_EQ(r.exit_code, 2) << Describe(r);
  r = Tcpcal("serve --left 10.0.0.1 --right 10.0.0.2 --preset paper-2015 --port 70000" + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--port: expected 0..65535"), std::string::npos) << Describe(r);
  r = Tcpcal("serve --left 10.0.0.1 --right 10.0.0.2 --preset paper-2015 --timeout-s 0" + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--timeout-s: must be a positive number"), std::string::npos) << Describe(r);
  // The tolerance of a verification run (the poses of plan --verify), checked before any camera.
  r = Tcpcal("serve --left 10.0.0.1 --right 10.0.0.2 --preset paper-2015 --tolerance-mm -1" + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--tolerance-mm"), std::string::npos) << Describe(r);
  r = Tcpcal("serve --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--tolerance-mm"), std::string::npos) << Describe(r);
  EXPECT_NE(r.out.find("plan --verify"), std::string::npos) << Describe(r);
  r = Tcpcal("capture --left 10.0.0.1 --right 10.0.0.2 --count 0 --out " + dir.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--count: must be >= 1"), std::string::npos) << Describe(r);
}

// Exit 0 when Aravis sees a camera, 1 when it sees none (a script can test for cameras).
TEST(ServeCli, CaptureListExitsOneWithoutACamera) {
  const Result r = Tcpcal("capture --list");
  const bool none = r.out.find("no camera found") != std::string::npos;
  EXPECT_EQ(r.exit_code, none ? 1 : 0) << Describe(r);
}

TEST(ServeCli, PlanWritesSocketClients) {
  const std::filesystem::path dir = ScratchDir("plan_socket");
  const std::string plan =
      "plan --preset paper-2015 --start '[[1037.526042,0,1384.185389],[0.382683,0,0.923880,0]]' "
      "--tcp-mm 0,0,165 --robot irb2400 --out " +
      (dir / "plan").string();
  Result r = Tcpcal(plan + " --capture socket --server 10.1.2.3:50711");
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  const std::string rapid = ReadAll(dir / "plan" / "tcpcal_calib.mod");
  EXPECT_NE(rapid.find("SocketConnect tcpcal_socket, \"10.1.2.3\", 50711;"), std::string::npos);
  EXPECT_NE(rapid.find("SocketSend tcpcal_socket \\Str:=\"HELLO 18 abb\\0A\";"), std::string::npos);
  const std::string ur = ReadAll(dir / "plan" / "tcpcal_calib.script");
  EXPECT_NE(ur.find("socket_open(\"10.1.2.3\", 50711, \"tcpcal\")"), std::string::npos);
  r = Tcpcal(plan + " --server 10.1.2.3:50711");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--server: needs --capture socket"), std::string::npos) << Describe(r);
  r = Tcpcal(plan + " --capture socket --server 10.1.2.3");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--server: expected HOST:PORT"), std::string::npos) << Describe(r);
  r = Tcpcal(plan + " --capture socket --server 10.1.2.3:0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("port '0': expected 1..65535"), std::string::npos) << Describe(r);
}

}  // namespace
}  // namespace tcpcal::cli::testing
