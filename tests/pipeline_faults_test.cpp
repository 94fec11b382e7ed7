// Faults in pipelines, for every tool: an output that cannot be written (a full disk,
// /dev/full, a closed stdout, a reader that has gone) and an input pipe that ends early must each
// end with exit 5 (output) or 3 (input), a message, and no file left behind (no truncated output,
// no temporary).
#include <dirent.h>
#include <sys/stat.h>

#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sq/io/json_io.h"
#include "test_support.h"

namespace sq::pipeline_faults_test {
namespace {

using test::Entries;
using test::ToolPath;

bool IsCharDevice(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISCHR(st.st_mode);
}

// One run of each tool that writes a large output (well over a 64 KiB pipe buffer, so that a reader
// which stops after 10 bytes makes the write fail for certain), with "@OUT@" for the output path.
struct ToolRun {
  std::string name;
  std::string command;  // with @OUT@
};

class PipelineFaults : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(test::ScratchDir());
    const std::string d = *dir_;
    // A scene cloud (object and table, about 10^4 points) and a fitted model of it.
    const auto scene = test::Run(ToolPath("sq-eval") + " scene --superquadric 0.06,0.08,0.1,0.5,0.5 --table-radius 0.15 --seed 3 -o " +
                                 d + "/scene.pcd --truth " + d + "/truth.json");
    ASSERT_EQ(scene.exit_code, 0) << scene.err;
    const Superquadric bottle = test::UprightCylinder(0.03, 0.09, Vector3d(-0.3, 0.1, -0.1));
    test::WriteText(d + "/fit.json", nlohmann::json{{"superquadric", SuperquadricToJson(bottle)}}.dump());
    const auto pair = test::Run(ToolPath("stereo-cloud") + " -q --make-synthetic " + d + "/pair");
    ASSERT_EQ(pair.exit_code, 0) << pair.err;
  }
  static void TearDownTestSuite() { delete dir_; }

  void SetUp() override { out_dir_ = test::ScratchDir(); }

  std::vector<ToolRun> Runs() const {
    const std::string d = *dir_;
    const std::string robot = test::IcubYamlPath();
    return {
        {"sq-fit", ToolPath("sq-fit") + " -q " + d + "/scene.pcd -o " + out_dir_ + "/m.json --mesh @OUT@"},
        {"sq-filter", ToolPath("sq-filter") + " -q --plane off --no-cluster --voxel 0 --format pcd-ascii " + d +
                          "/scene.pcd -o @OUT@"},
        {"sq-grasp", ToolPath("sq-grasp") + " -q --robot " + robot + " " + d + "/fit.json -o " + out_dir_ +
                         "/g.json --mesh @OUT@"},
        {"sq-eval", ToolPath("sq-eval") + " scene --superquadric 0.06,0.08,0.1,0.5,0.5 --table-radius 0.15 --seed 3 --truth " + out_dir_ +
                        "/t.json -o @OUT@"},
        {"stereo-cloud", ToolPath("stereo-cloud") + " -q --calib " + d + "/pair/calib.yaml " + d + "/pair/left.png " +
                             d + "/pair/right.png -o @OUT@"},
    };
  }

  static std::string With(std::string command, const std::string& out) {
    command.replace(command.find("@OUT@"), 5, out);
    return command;
  }

  static std::string* dir_;
  std::string out_dir_;
};
std::string* PipelineFaults::dir_ = nullptr;

TEST_F(PipelineFaults, EveryToolWritesItsLargeOutput) {
  // The reference: each run succeeds, and its output is larger than a pipe buffer.
  for (const auto& run : Runs()) {
    const auto r = test::Run(With(run.command, out_dir_ + "/ok.out"));
    ASSERT_EQ(r.exit_code, 0) << run.name << ": " << r.err;
    EXPECT_GT(test::ReadText(out_dir_ + "/ok.out").size(), 70'000u) << run.name;
  }
}

TEST_F(PipelineFaults, FullDiskAsStdoutOrAsTheOutputFile) {
  for (const auto& run : Runs()) {
    auto r = test::Run(With(run.command, "-") + " > /dev/full");
    EXPECT_EQ(r.exit_code, 5) << run.name << ": " << r.err;
    EXPECT_NE(r.err.find("stdout: write failed"), std::string::npos) << run.name << ": " << r.err;
    // /dev/full named as the output: written in place (a device is never replaced by a renamed
    // temporary), ENOSPC reported.
    r = test::Run(With(run.command, "/dev/full"));
    EXPECT_EQ(r.exit_code, 5) << run.name << ": " << r.err;
    EXPECT_NE(r.err.find("/dev/full: write failed"), std::string::npos) << run.name << ": " << r.err;
    EXPECT_TRUE(IsCharDevice("/dev/full")) << run.name << " replaced /dev/full";
  }
}

TEST_F(PipelineFaults, FileSizeLimitLeavesNoTruncatedFile) {
  // `ulimit -f 2` (2 KiB) stands in for a disk that fills up during the write: the write fails with
  // EFBIG, the temporary is removed and nothing appears under the output's name.
  for (const auto& run : Runs()) {
    const auto r = test::Run("bash -c 'ulimit -f 2; " + With(run.command, out_dir_ + "/limited.out") + "'");
    EXPECT_EQ(r.exit_code, 5) << run.name << ": " << r.err;
    // (sq-grasp and sq-eval scene write their JSON first: that is the write that fails.)
    EXPECT_NE(r.err.find(": write failed: File too large"), std::string::npos) << run.name << ": " << r.err;
    EXPECT_FALSE(test::FileExists(out_dir_ + "/limited.out")) << run.name;
    for (const auto& name : Entries(out_dir_))
      EXPECT_EQ(name.find(".tmp."), std::string::npos) << run.name << " left " << name;
  }
}

TEST_F(PipelineFaults, ClosedStdoutAndAReaderThatStops) {
  for (const auto& run : Runs()) {
    auto r = test::Run(With(run.command, "-") + " >&-");
    EXPECT_EQ(r.exit_code, 5) << run.name << ": " << r.err;
    EXPECT_NE(r.err.find("stdout"), std::string::npos) << run.name << ": " << r.err;
    // `| head -c 10`: the reader goes after 10 bytes; the rest of the write fails with EPIPE
    // (SIGPIPE is ignored so that the tool can say so).
    r = test::Run("bash -c '" + With(run.command, "-") + " | head -c 10 > /dev/null; echo status=${PIPESTATUS[0]}'");
    EXPECT_NE(r.out.find("status=5"), std::string::npos) << run.name << ": " << r.out << r.err;
    EXPECT_NE(r.err.find("stdout: write failed"), std::string::npos) << run.name << ": " << r.err;
  }
}

TEST_F(PipelineFaults, AFifoAsTheOutputIsWrittenInPlace) {
  // A named pipe (like /dev/fd/N of `-o >(gzip > x.gz)`) is not a regular file: the bytes go into
  // it, and it stays a FIFO.
  const std::string fifo = out_dir_ + "/fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto r = test::Run("cat " + fifo + " > " + out_dir_ + "/got & " +
                           ToolPath("sq-fit") + " -q " + *dir_ + "/scene.pcd -o " + fifo + "; s=$?; wait; exit $s");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto doc = ParseJson(test::ReadText(out_dir_ + "/got"), "got");
  ASSERT_TRUE(doc.ok()) << doc.status().message();
  EXPECT_TRUE(doc->contains("superquadric"));
  struct stat st {};
  ASSERT_EQ(::stat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
}

TEST_F(PipelineFaults, AnInputPipeThatEndsEarly) {
  const std::string d = *dir_;
  const std::string robot = test::IcubYamlPath();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"head -c 300 " + d + "/scene.pcd | " + ToolPath("sq-fit") + " -q - -o " + out_dir_ + "/cut.json", "sq-fit"},
      {"head -c 300 " + d + "/scene.pcd | " + ToolPath("sq-filter") + " -q - -o " + out_dir_ + "/cut.pcd", "sq-filter"},
      {"head -c 40 " + d + "/fit.json | " + ToolPath("sq-grasp") + " -q --robot " + robot + " - -o " + out_dir_ +
           "/cut.json",
       "sq-grasp"},
      {"head -c 40 " + d + "/fit.json | " + ToolPath("sq-eval") + " score --truth " + d + "/truth.json --fit - -o " +
           out_dir_ + "/cut.json",
       "sq-eval"},
  };
  for (const auto& [command, name] : cases) {
    const auto r = test::Run(command);
    EXPECT_EQ(r.exit_code, 3) << name << ": " << r.err;
    EXPECT_NE(r.err.find("stdin"), std::string::npos) << name << ": " << r.err;
    EXPECT_TRUE(Entries(out_dir_).empty()) << name << " wrote something";
  }
}

}  // namespace
}  // namespace sq::pipeline_faults_test
