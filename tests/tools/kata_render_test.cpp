// `kata render` as a user runs it (a child process): the strip of a real HDM05 kick
// against tables kata train wrote, the PNG it writes, the table it prints, and every
// kind of bad input refused with a message that names it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "engine/io/input_error.hpp"
#include "tests/support/mocap_data.hpp"
#include "tests/tools/kata_command.hpp"
#include "tools/picture/png.hpp"

namespace kata {
namespace {

using test::CommandResult;
using test::kata;

class KataRender : public test::RealData {
 protected:
  void SetUp() override {
    test::RealData::SetUp();
    if (HasFatalFailure()) return;
    dir_ = test::process_temp_dir("kata-render");
    kick_ = path("asfamc/hdm05_kickLFront");
    if (!std::filesystem::exists(dir_ + "/kick.tables")) {
      const CommandResult trained = test::train_kick_tables(dir_, kick_);
      ASSERT_EQ(trained.exit_code, 0) << trained.out;
    }
  }
  std::string render(const std::string& extra) const {
    return "render --tables " + dir_ + "/kick.tables --input " + kick_ +
           "/HDM_bk_kickLFront1Reps_009_120.amc --skeleton " + kick_ + "/HDM_bk.asf " + extra;
  }
  std::string dir_, kick_;
};

TEST_F(KataRender, WritesTheStripAndPrintsWhatEachColumnShows) {
  const std::string png = dir_ + "/strip.png";
  const CommandResult run = kata(render("--strip " + png + " --frames 6"));
  ASSERT_EQ(run.exit_code, 0) << run.out;
  const picture::Canvas strip = picture::read_png(png);
  EXPECT_EQ(strip.width(), 64 + 6 * 190 + 16);
  EXPECT_GT(strip.height(), 2 * 80 + 200);  // two rows of at least 80 px, the labels
  EXPECT_NE(run.out.find("6 shown"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("left_foot peak over all"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("wrote " + png), std::string::npos) << run.out;
  // Six column rows, numbered 0..5, each naming the motion.
  for (int i = 0; i < 6; ++i) EXPECT_NE(run.out.find("      " + std::to_string(i) + " "), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("front_kick / "), std::string::npos) << run.out;
}

TEST_F(KataRender, RefusesBadInputByName) {
  const std::string bad = dir_ + "/bad.c3d";
  std::ofstream(bad) << "not a c3d file";
  std::filesystem::create_directories(dir_ + "/taken.png");  // a folder where the PNG should go
  const std::string punch = path("bvh/bandai_namco/dataset-1_punch_normal_001.bvh");
  const struct {
    std::string arguments, message;
  } cases[] = {
      {"render --tables " + dir_ + "/kick.tables --input " + bad + " --strip " + dir_ + "/x.png", bad},
      {"render --tables " + dir_ + "/kick.tables --input " + punch + " --strip " + dir_ + "/x.png",
       punch + ": no marker '"},
      {render("--strip " + dir_ + "/x.png --frames 0"), "--frames 0: must be 1..32"},
      {render("--strip " + dir_ + "/x.png --frames 33"), "--frames 33: must be 1..32"},
      {render("--strip /no/such/dir/x.png"), "--strip /no/such/dir/x.png: no directory /no/such/dir"},
      {render("--strip " + dir_ + "/x.svg"), "the output must end in .png"},
      {render("--strip " + dir_ + "/taken.png"), dir_ + "/taken.png"},
      {"render --tables /no/such.tables --input " + bad + " --strip " + dir_ + "/x.png", "/no/such.tables"},
      {"render --tables " + dir_ + "/kick.tables --strip " + dir_ + "/x.png", "--input is required"},
      {render("--strip " + dir_ + "/x.png --recogniser fastest"), "--recogniser: fastest not in"},
  };
  for (const auto& c : cases) {
    const CommandResult run = kata(c.arguments);
    EXPECT_NE(run.exit_code, 0) << c.arguments;
    EXPECT_NE(run.out.find(c.message), std::string::npos) << c.arguments << "\n" << run.out;
    EXPECT_EQ(run.out.find("internal error"), std::string::npos) << run.out;
  }
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/x.png"));
}

}  // namespace
}  // namespace kata
