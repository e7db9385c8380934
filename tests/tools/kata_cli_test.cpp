// The command line as a user meets it: real files in, JSON and files out, one-line
// errors and non-zero exits for bad input.
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/io/read_recording.hpp"
#include "engine/io/text_cursor.hpp"
#include "tests/support/mocap_data.hpp"
#include "tests/tools/allocation_report.hpp"
#include "tests/tools/kata_command.hpp"

namespace kata {
namespace {

using test::CommandResult;
using test::kata;

std::string temp_dir() { return test::process_temp_dir("kata-cli"); }

std::string read_whole(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class Cli : public test::RealData {
 protected:
  nlohmann::json inspect(const std::string& arguments) {
    const CommandResult run = kata("inspect --json " + arguments);
    EXPECT_EQ(run.exit_code, 0) << run.out;
    return nlohmann::json::parse(run.out);
  }
};

TEST_F(Cli, InspectReportsTheReadmeFactsOfTheC3dFiles) {
  const auto cmu = inspect(path("c3d/cmu_135_02.c3d"));
  EXPECT_EQ(cmu["format"], "c3d");
  EXPECT_EQ(cmu["schema"], "kata.inspect/1");
  EXPECT_EQ(cmu["markers"], 41);
  EXPECT_EQ(cmu["rate_hz"], 120.0);
  EXPECT_EQ(cmu["frames"], 5202);
  EXPECT_NEAR(cmu["duration_s"].get<double>(), 43.35, 0.01);
  EXPECT_EQ(cmu["invalid_samples"], 0);
  EXPECT_EQ(cmu["labels"][0], "male:LFHD");
  EXPECT_EQ(cmu["labels"][40], "male:RMT5");
  const auto hdm = inspect(path("c3d/HDM_bd_05-01_01_120.c3d"));
  EXPECT_EQ(hdm["markers"], 44);
  EXPECT_EQ(hdm["frames"], 5920);
  EXPECT_EQ(hdm["rate_hz"], 120.0);
}

TEST_F(Cli, TrainNeverOverwritesItsInputsAndAFailedReportKeepsTheOldTables) {
  const std::string dir = test::process_temp_dir("kata-train-outputs");
  const std::string kick = path("asfamc/hdm05_kickLFront");
  const std::string plan = test::write_kick_plan(dir, kick);
  const std::string plan_text = [&] {
    std::ifstream in(plan);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }();
  const CommandResult onto_plan = kata("train " + plan + " -o " + plan + " --no-leave-one-out");
  EXPECT_EQ(onto_plan.exit_code, 2) << onto_plan.out;  // a usage error: the option's value
  EXPECT_NE(onto_plan.out.find("is the plan: not overwritten"), std::string::npos) << onto_plan.out;
  const std::string recording = kick + "/HDM_bd_kickLFront1Reps_001_120.amc";
  const CommandResult onto_recording = kata("train " + plan + " -o " + dir + "/x.tables --report " + recording);
  EXPECT_EQ(onto_recording.exit_code, 2) << onto_recording.out;
  EXPECT_NE(onto_recording.out.find("is a recording of the plan"), std::string::npos) << onto_recording.out;
  {
    std::ifstream in(plan);
    EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()), plan_text);
  }
  // The report cannot be written: the old tables stay as they were.
  const std::string tables = dir + "/kick.tables";
  { std::ofstream(tables) << "old"; }
  const CommandResult no_report =
      kata("train " + plan + " -o " + tables + " --no-leave-one-out --report " + dir + "/no/such/folder/r.json");
  EXPECT_EQ(no_report.exit_code, 1) << no_report.out;
  std::ifstream in(tables);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()), "old");
}

TEST_F(Cli, InspectReadsAmcWithItsSkeletonAndBvh) {
  const auto amc = inspect(path("asfamc/cmu124/124_01.amc") + " --skeleton " + path("asfamc/cmu124/124.asf"));
  EXPECT_EQ(amc["format"], "asf/amc");
  EXPECT_EQ(amc["frames"], 643);
  EXPECT_EQ(amc["markers"], 31);  // the root and 30 bones as virtual markers
  EXPECT_EQ(amc["rate_hz"], 120.0);
  EXPECT_EQ(amc["rate_assumed"], true);  // AMC states no rate: --amc-rate's
  const auto bvh = inspect(path("bvh/bandai_namco/dataset-1_punch_normal_001.bvh"));
  EXPECT_EQ(bvh["format"], "bvh");
  EXPECT_EQ(bvh["rate_assumed"], false);
  EXPECT_EQ(bvh["markers"], 22);
  EXPECT_EQ(bvh["frames"], 224);
  EXPECT_NEAR(bvh["rate_hz"].get<double>(), 30.0, 1e-3);
}

TEST_F(Cli, InspectTextOutputNamesEveryField) {
  const CommandResult run = kata("inspect " + path("c3d/cmu_135_02.c3d"));
  ASSERT_EQ(run.exit_code, 0) << run.out;
  for (const char* field : {"format    c3d", "markers   41", "rate      120 Hz", "frames    5202 (43.350 s)",
                            "invalid   0 of 213282", "male:LFHD"}) {
    EXPECT_NE(run.out.find(field), std::string::npos) << field << "\n" << run.out;
  }
}

TEST_F(Cli, ConvertResamplesAndTakesASubsetToTrcAndCsv) {
  const std::string out = temp_dir() + "/head.trc";
  const CommandResult run =
      kata("convert " + path("c3d/cmu_135_02.c3d") + " --rate 30 --markers male:LFHD,male:RFHD,male:LANK -o " + out);
  ASSERT_EQ(run.exit_code, 0) << run.out;
  const auto j = inspect(out);
  EXPECT_EQ(j["markers"], 3);
  EXPECT_EQ(j["rate_hz"], 30.0);
  EXPECT_EQ(j["frames"], 1301);  // frames 0, 4, ..., 5200 of 5202
  EXPECT_EQ(j["labels"][2], "male:LANK");

  const std::string csv = temp_dir() + "/kick.csv";
  const CommandResult csv_run = kata("convert " + path("asfamc/cmu135/135_04.amc") + " --skeleton " +
                                     path("asfamc/cmu135/135.asf") + " --rate 30 -o " + csv);
  ASSERT_EQ(csv_run.exit_code, 0) << csv_run.out;
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("frame,time_s,root_x,root_y,root_z,", 0), 0u) << header;
  std::size_t rows = 0;
  for (std::string line; std::getline(in, line);) ++rows;
  EXPECT_EQ(rows, 329u);  // 1316 frames at 120 Hz -> frames 0, 4, ..., 1312
}

// --turn: the take as a capture system whose axes lie otherwise records it: every
// marker of every frame at (-y, x, z) for a quarter turn, validity kept.
TEST_F(Cli, ConvertTurnsARecordingAboutTheVertical) {
  const std::string plain = temp_dir() + "/plain.trc", turned = temp_dir() + "/turned.trc";
  const std::string source = path("asfamc/cmu135/135_04.amc") + " --skeleton " + path("asfamc/cmu135/135.asf");
  ASSERT_EQ(kata("convert " + source + " --rate 30 -o " + plain).exit_code, 0);
  const CommandResult run = kata("convert " + source + " --rate 30 --turn 90 -o " + turned);
  ASSERT_EQ(run.exit_code, 0) << run.out;
  const Recording a = read_recording(plain), b = read_recording(turned);
  ASSERT_EQ(a.frame_count(), b.frame_count());
  ASSERT_EQ(a.layout().labels, b.layout().labels);
  ASSERT_GT(a.frame_count(), 0u);
  for (std::size_t f = 0; f < a.frame_count(); ++f) {
    for (std::size_t m = 0; m < a.marker_count(); ++m) {
      ASSERT_EQ(a.valid(f, m), b.valid(f, m)) << f << " " << m;
      if (!a.valid(f, m)) continue;
      ASSERT_NEAR(b.position(f, m).x(), -a.position(f, m).y(), 0.01) << f << " " << m;
      ASSERT_NEAR(b.position(f, m).y(), a.position(f, m).x(), 0.01) << f << " " << m;
      ASSERT_NEAR(b.position(f, m).z(), a.position(f, m).z(), 0.01) << f << " " << m;
    }
  }
  const CommandResult bad = kata("convert " + source + " --turn 400 -o " + turned);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.out.find("--turn"), std::string::npos) << bad.out;
}

TEST_F(Cli, BadInputGivesOneLineErrorsAndNonZeroExits) {
  const std::string dir = temp_dir();
  { std::ofstream(dir + "/short.c3d") << "not a c3d"; }
  const CommandResult truncated = kata("inspect " + dir + "/short.c3d");
  EXPECT_EQ(truncated.exit_code, 1);
  EXPECT_EQ(truncated.out.rfind("kata: error: " + dir + "/short.c3d: byte ", 0), 0u) << truncated.out;
  EXPECT_EQ(std::count(truncated.out.begin(), truncated.out.end(), '\n'), 1) << truncated.out;

  const CommandResult missing_skeleton = kata("inspect " + path("asfamc/cmu124/124_01.amc"));
  EXPECT_EQ(missing_skeleton.exit_code, 1);
  EXPECT_NE(missing_skeleton.out.find("needs its ASF skeleton (--skeleton FILE.asf)"), std::string::npos);

  const CommandResult unknown_marker =
      kata("convert " + path("c3d/cmu_135_02.c3d") + " --markers NOPE -o " + dir + "/x.trc");
  EXPECT_EQ(unknown_marker.exit_code, 1);
  EXPECT_NE(unknown_marker.out.find("no marker 'NOPE'"), std::string::npos) << unknown_marker.out;

  const CommandResult bad_extension = kata("convert " + path("c3d/cmu_135_02.c3d") + " -o " + dir + "/x.xyz");
  EXPECT_EQ(bad_extension.exit_code, 2);  // a usage error: the option's value
  EXPECT_NE(bad_extension.out.find("must end in .trc, .csv or .c3d"), std::string::npos);

  const CommandResult unknown_type = kata("inspect " + path("README.md"));
  EXPECT_EQ(unknown_type.exit_code, 1);
  EXPECT_NE(unknown_type.out.find("unknown file type '.md'"), std::string::npos);

  const CommandResult no_such_file = kata("inspect /nonexistent.c3d");
  EXPECT_NE(no_such_file.exit_code, 0);

  const CommandResult bad_rate = kata("convert " + path("c3d/cmu_135_02.c3d") + " --rate -3 -o " + dir + "/x.trc");
  EXPECT_NE(bad_rate.exit_code, 0);
}

TEST_F(Cli, SegmentReportsSplitPointsAndPrimitivesAndDrawsThePlot) {
  const std::string plot = temp_dir() + "/pitch.svg";
  const CommandResult run = kata("segment --json " + path("asfamc/cmu124/124_01.amc") + " --skeleton " +
                                 path("asfamc/cmu124/124.asf") + " --plot " + plot);
  ASSERT_EQ(run.exit_code, 0) << run.out;
  const auto j = nlohmann::json::parse(run.out);
  EXPECT_EQ(j["schema"], "kata.segment/1");
  EXPECT_EQ(j["rate_hz"], 30.0);
  EXPECT_EQ(j["frames"], 161);
  EXPECT_FALSE(j["split_points"].empty());
  ASSERT_FALSE(j["primitives"].empty());
  for (const auto& p : j["primitives"]) {
    EXPECT_LT(p["start"].get<int>(), p["end"].get<int>());
    EXPECT_TRUE(p["group"].is_string());
    EXPECT_GT(p["peak_speed_mm_s"].get<double>(), 0);
  }
  std::ifstream svg(plot);
  std::string head;
  std::getline(svg, head);
  EXPECT_EQ(head.rfind("<svg", 0), 0u) << head;
}

TEST_F(Cli, TrainWritesTablesAndTheTableOneReport) {
  const std::string dir = temp_dir();
  const std::string kick = path("asfamc/hdm05_kickLFront");
  test::write_kick_plan(dir, kick);
  const CommandResult run =
      kata("train " + dir + "/kick.toml -o " + dir + "/kick.tables --report " + dir + "/kick.json");
  ASSERT_EQ(run.exit_code, 0) << run.out;
  EXPECT_TRUE(std::filesystem::exists(dir + "/kick.tables"));
  std::ifstream in(dir + "/kick.json");
  const auto j = nlohmann::json::parse(in);
  ASSERT_EQ(j["motions"].size(), 1u);
  EXPECT_EQ(j["motions"][0]["name"], "front_kick");
  for (const auto& p : j["motions"][0]["primitives"]) {
    for (const char* key : {"start", "end", "objective_group", "variables", "r2", "adjusted_r2", "residual_sd"}) {
      EXPECT_TRUE(p.contains(key)) << key;
    }
    EXPECT_GE(p["variables"].size(), 2u);
  }
  EXPECT_EQ(j["schema"], "kata.train/1");
  EXPECT_EQ(j["user_markers"]["grouping"], "asf");
  EXPECT_EQ(j["user_markers"]["root"], "pelvis");

  // kata inspect on the tables: the ids the pose packet carries, frames, objectives,
  // variables as the report names them, the user markers in order.
  const auto t = inspect(dir + "/kick.tables");
  EXPECT_EQ(t["schema"], "kata.inspect/1");
  EXPECT_EQ(t["format"], "tables");
  EXPECT_EQ(t["user_markers"], j["user_markers"]["markers"]);
  ASSERT_EQ(t["motions"].size(), 1u);
  EXPECT_EQ(t["motions"][0]["id"], 0);
  EXPECT_EQ(t["motions"][0]["name"], "front_kick");
  const auto& primitives = t["motions"][0]["primitives"];
  ASSERT_EQ(primitives.size(), j["motions"][0]["primitives"].size());
  for (std::size_t i = 0; i < primitives.size(); ++i) {
    EXPECT_EQ(primitives[i]["id"], i);
    EXPECT_EQ(primitives[i]["actor_start"], j["motions"][0]["primitives"][i]["start"]);
    EXPECT_EQ(primitives[i]["variables"], j["motions"][0]["primitives"][i]["variables"]);
    EXPECT_EQ(primitives[i]["objective_group"], j["motions"][0]["primitives"][i]["objective_group"]);
    // One paired actor frame per reference frame, inside the primitive, never decreasing.
    const auto& paired = primitives[i]["reference_actor_frames"];
    ASSERT_EQ(paired.size(), primitives[i]["reference_frames"].get<std::size_t>());
    for (std::size_t k = 0; k < paired.size(); ++k) {
      EXPECT_GE(paired[k], primitives[i]["actor_start"]);
      EXPECT_LT(paired[k], primitives[i]["actor_end"]);
      if (k > 0) {
        EXPECT_GE(paired[k], paired[k - 1]);
      }
    }
  }
  const CommandResult text = kata("inspect " + dir + "/kick.tables");
  EXPECT_EQ(text.exit_code, 0);
  EXPECT_NE(text.out.find("motion 0  front_kick"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("primitive 0  frames"), std::string::npos) << text.out;
  EXPECT_NE(kata("inspect --groups " + dir + "/kick.tables").exit_code, 0);
}

TEST_F(Cli, TrainRefusesABadPlanNamingTheKeyAndAnUnrelatedUser) {
  const std::string dir = temp_dir();
  { std::ofstream(dir + "/typo.toml") << "rate_hz = 30\nalgin = \"dtw\"\n"; }
  const CommandResult typo = kata("train " + dir + "/typo.toml -o " + dir + "/x.tables");
  EXPECT_EQ(typo.exit_code, 1);
  EXPECT_NE(typo.out.find("unknown key 'algin'"), std::string::npos) << typo.out;

  const std::string kick = path("asfamc/hdm05_kickLFront"), thr = path("asfamc/hdm05_throwBasketball");
  {
    std::ofstream plan(dir + "/mismatch.toml");
    plan << "[[motion]]\nname = \"kick\"\nactor = { file = \"" << kick
         << "/HDM_bd_kickLFront1Reps_001_120.amc\", skeleton = \"" << kick << "/HDM_bd.asf\" }\nusers = [ { file = \""
         << thr << "/HDM_bk_throwBasketball_004_120.amc\", skeleton = \"" << thr << "/HDM_bk.asf\" } ]\n";
  }
  const CommandResult mismatch = kata("train " + dir + "/mismatch.toml -o " + dir + "/y.tables");
  EXPECT_EQ(mismatch.exit_code, 1);
  EXPECT_NE(mismatch.out.find("motion 'kick', user take"), std::string::npos) << mismatch.out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/y.tables"));

  {
    std::ofstream plan(dir + "/past_end.toml");
    plan << "[[motion]]\nname = \"kick\"\nactor = { file = \"" << kick
         << "/HDM_bd_kickLFront1Reps_001_120.amc\", skeleton = \"" << kick
         << "/HDM_bd.asf\", frames = [0, 1000000] }\nusers = [ { file = \"" << kick
         << "/HDM_bk_kickLFront1Reps_007_120.amc\", skeleton = \"" << kick << "/HDM_bk.asf\" } ]\n";
  }
  const CommandResult past_end = kata("train " + dir + "/past_end.toml -o " + dir + "/z.tables");
  EXPECT_EQ(past_end.exit_code, 1);
  EXPECT_NE(past_end.out.find("HDM_bd_kickLFront1Reps_001_120.amc: frames = [0, 1000000] reach past its end: it has "),
            std::string::npos)
      << past_end.out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/z.tables"));
}

TEST_F(Cli, TrainReadsEverySettingFromThePlanAndRefusesOneOutOfRange) {
  const std::string dir = temp_dir();
  // Every key that --help lists is documented in docs/tables-format.md's plan section.
  const CommandResult help = kata("train --help");
  ASSERT_EQ(help.exit_code, 0) << help.out;
  std::ifstream doc(std::string(KATA_SOURCE_DIR) + "/docs/tables-format.md");
  const std::string docs((std::istreambuf_iterator<char>(doc)), std::istreambuf_iterator<char>());
  const std::string plan_section = docs.substr(docs.find("## The plan"));
  std::size_t listed = 0;
  for (std::size_t at = help.out.find("  ["); at != std::string::npos; at = help.out.find("  [", at + 1)) {
    const std::size_t key_start = help.out.find("] ", at) + 2;
    const std::string key = help.out.substr(key_start, help.out.find(' ', key_start) - key_start);
    EXPECT_NE(plan_section.find("\n" + key + " = "), std::string::npos) << key << " is not in docs/tables-format.md";
    ++listed;
  }
  EXPECT_GE(listed, 20u);
  const std::string kick = path("asfamc/hdm05_kickLFront");
  const auto plan_with = [&](const std::string& name, const std::string& settings) {
    std::ofstream plan(dir + "/" + name);
    plan << settings << "\n[[motion]]\nname = \"kick\"\nactor = { file = \"HDM_bd_kickLFront1Reps_001_120.amc\", "
         << "skeleton = \"HDM_bd.asf\" }\nusers = [ { file = \"HDM_bk_kickLFront1Reps_007_120.amc\", skeleton = "
         << "\"HDM_bk.asf\" } ]\n";
    return dir + "/" + name;
  };
  // Paths relative to --data-dir; a setting changes what is trained (3 variables at most).
  const CommandResult three =
      kata("train " + plan_with("three.toml", "[regression]\nmax_variables = 3\n") + " --data-dir " + kick + " -o " +
           dir + "/three.tables --report " + dir + "/three.json");
  ASSERT_EQ(three.exit_code, 0) << three.out;
  std::ifstream in(dir + "/three.json");
  const auto j = nlohmann::json::parse(in);
  for (const auto& p : j["motions"][0]["primitives"]) EXPECT_LE(p["variables"].size(), 3u);
  const CommandResult range = kata("train " + plan_with("range.toml", "[segmentation]\nsmoothing_frames = 4\n") +
                                   " --data-dir " + kick + " -o " + dir + "/x.tables");
  EXPECT_EQ(range.exit_code, 1);
  EXPECT_NE(range.out.find("segmentation.smoothing_frames: must be an odd number from 1 to 31 frames"),
            std::string::npos)
      << range.out;
  // A word-valued setting: how the DTW pairs frames. The phase trains other pairs than
  // the pose (the default), so other variables are selected.
  const CommandResult phase =
      kata("train " + plan_with("phase.toml", "[alignment]\npair_by = \"phase\"\n") + " --data-dir " + kick + " -o " +
           dir + "/phase.tables --report " + dir + "/phase.json");
  ASSERT_EQ(phase.exit_code, 0) << phase.out;
  const CommandResult pose = kata("train " + plan_with("pose.toml", "") + " --data-dir " + kick + " -o " + dir +
                                  "/pose.tables --report " + dir + "/pose.json");
  ASSERT_EQ(pose.exit_code, 0) << pose.out;
  const auto variables_of = [&](const std::string& report) {
    std::ifstream file(report);
    const auto json = nlohmann::json::parse(file);
    std::string all;
    for (const auto& p : json["motions"][0]["primitives"]) all += p["variables"].dump();
    return all;
  };
  EXPECT_NE(variables_of(dir + "/phase.json"), variables_of(dir + "/pose.json"));
  const CommandResult word = kata("train " + plan_with("word.toml", "[alignment]\npair_by = \"time\"\n") +
                                  " --data-dir " + kick + " -o " + dir + "/x.tables");
  EXPECT_EQ(word.exit_code, 1);
  EXPECT_NE(word.out.find("alignment.pair_by: must be \"pose\" or \"phase\""), std::string::npos) << word.out;
  const CommandResult unknown = kata("train " + plan_with("unknown.toml", "[regression]\nmax_variable = 3\n") +
                                     " --data-dir " + kick + " -o " + dir + "/x.tables");
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_NE(unknown.out.find("unknown key 'max_variable'"), std::string::npos) << unknown.out;
}

TEST_F(Cli, TrainMatrixCountsWhatTrainsAndWhatIsRefused) {
  const CommandResult run = kata("train --matrix " + path("asfamc/hdm05_throwBasketball") + " --same-motion-only");
  ASSERT_EQ(run.exit_code, 0) << run.out;
  EXPECT_NE(run.out.find("9 takes from 1 folders at 30 Hz"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("self               9        9        0"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("same motion       54       54        0"), std::string::npos) << run.out;
}

TEST_F(Cli, TheKarateTablesOfTheRecognitionTestsTrainFromTheirPlan) {
  const std::string dir = temp_dir();
  const CommandResult run =
      kata("train " + std::string(KATA_SOURCE_DIR) + "/tests/plans/cmu135_karate.toml --data-dir " + test::mocap_dir() +
           " -o " + dir + "/karate.tables");
  ASSERT_EQ(run.exit_code, 0) << run.out;
  for (const char* motion : {"front_kick", "oi_zuki", "yoko_geri"}) EXPECT_NE(run.out.find(motion), std::string::npos);
}

TEST(CliDemo, RunsTheMainJobWithoutAnyInputFile) {
  const std::string dir = temp_dir() + "/demo";
  const CommandResult run = kata("demo --out " + dir);
  ASSERT_EQ(run.exit_code, 0) << run.out;
  EXPECT_NE(run.out.find("30 markers, 67 frames at 30 Hz"), std::string::npos) << run.out;
  EXPECT_TRUE(std::filesystem::exists(dir + "/actor_punch_30hz_30markers.trc"));
  EXPECT_NE(run.out.find("4. cut it into simple motions"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("punch.tables: the tables the run time will load"), std::string::npos) << run.out;
  EXPECT_TRUE(std::filesystem::exists(dir + "/punch.tables"));
  // To the end: a new visitor through the frame step against the truth, the pictures,
  // what to try next.
  EXPECT_NE(run.out.find("7. a new visitor"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("the actor frame shown against the truth: median"), std::string::npos) << run.out;
  for (const char* file : {"/visitor_punch_30hz.trc", "/segmentation.svg", "/strip.png"}) {
    EXPECT_GT(std::filesystem::file_size(dir + file), 100u) << file;
  }
  EXPECT_EQ(read_whole(dir + "/strip.png").substr(1, 3), "PNG");
  EXPECT_NE(read_whole(dir + "/segmentation.svg").find("<svg"), std::string::npos);
  EXPECT_NE(run.out.find("next: "), std::string::npos) << run.out;
}

std::vector<std::string> read_lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

nlohmann::json inspect_json(const std::string& file) {
  const CommandResult run = kata("inspect --json " + file);
  EXPECT_EQ(run.exit_code, 0) << run.out;
  return nlohmann::json::parse(run.out);
}

TEST(CliSynth, SynthesisesAUserOfTheEmbeddedPunchWithItsTruth) {
  const std::string dir = temp_dir() + "/synth-punch";
  std::filesystem::create_directories(dir);
  ASSERT_EQ(kata("synth -o " + dir + "/punch.trc").exit_code, 0);
  const CommandResult run = kata("synth --from " + dir + "/punch.trc --seed 3 --lag 0.2 -o " + dir +
                                 "/user.trc --truth " + dir + "/truth.csv");
  ASSERT_EQ(run.exit_code, 0) << run.out;
  EXPECT_NE(run.out.find("synthetic user of " + dir + "/punch.trc (groups cmu41, seed 3)"), std::string::npos)
      << run.out;
  const auto actor = inspect_json(dir + "/punch.trc"), user = inspect_json(dir + "/user.trc");
  EXPECT_EQ(user["markers"], 41);
  EXPECT_EQ(user["rate_hz"], 120.0);
  EXPECT_EQ(user["labels"], actor["labels"]);
  const std::vector<std::string> truth = read_lines(dir + "/truth.csv");
  ASSERT_FALSE(truth.empty());
  EXPECT_EQ(truth.front(), "user_frame,actor_frame");
  EXPECT_EQ(truth.size() - 1, user["frames"].get<std::size_t>());
  // 0.2 s at 120 Hz: 24 frames before the actor starts, then frame 0, and the user ends
  // with the actor's last frame.
  EXPECT_EQ(user["frames"].get<std::size_t>(), actor["frames"].get<std::size_t>() + 24);
  EXPECT_EQ(truth[1], "0,-1");
  EXPECT_EQ(truth[24], "23,-1");
  EXPECT_EQ(truth[25], "24,0.0000");
  const double last = std::stod(truth.back().substr(truth.back().find(',') + 1));
  EXPECT_NEAR(last, actor["frames"].get<double>() - 1, 1.0);
}

TEST_F(Cli, SynthesisesAUserOfAnHdm05KickWithItsTruth) {
  const std::string dir = temp_dir() + "/synth-kick";
  std::filesystem::create_directories(dir);
  const std::string kick = path("asfamc/hdm05_kickLFront/HDM_bd_kickLFront1Reps_002_120.amc");
  const std::string skeleton = path("asfamc/hdm05_kickLFront/HDM_bd.asf");
  const CommandResult run =
      kata("synth --from " + kick + " --skeleton " + skeleton + " --rate 30 --seed 5 --occlusion 0.05 -o " + dir +
           "/user.trc --truth " + dir + "/truth.csv");
  ASSERT_EQ(run.exit_code, 0) << run.out;
  EXPECT_NE(run.out.find("(groups asf, seed 5)"), std::string::npos) << run.out;
  const auto user = inspect_json(dir + "/user.trc");
  EXPECT_EQ(user["markers"], 31);  // the ASF skeleton's joints
  EXPECT_EQ(user["rate_hz"], 30.0);
  EXPECT_EQ(user["frames"], 59 + 6);  // 236 frames at 120 Hz -> 59 at 30 Hz, plus a 0.2 s lag
  EXPECT_GT(user["invalid_samples"].get<int>(), 0);
  const std::vector<std::string> truth = read_lines(dir + "/truth.csv");
  EXPECT_EQ(truth.front(), "user_frame,actor_frame");
  EXPECT_EQ(truth.size() - 1, user["frames"].get<std::size_t>());
  EXPECT_EQ(truth[7], "6,0.0000");
}

TEST(CliSynth, TheSameSeedWritesTheSameFiles) {
  const std::string dir = temp_dir() + "/synth-seed";
  std::filesystem::create_directories(dir);
  ASSERT_EQ(kata("synth -o " + dir + "/punch.trc --rate 30").exit_code, 0);
  // Each run in its own folder under the same file names (a TRC names its file).
  const auto user = [&](int seed, const std::string& name) {
    const std::string out = dir + "/" + name;
    std::filesystem::create_directories(out);
    const CommandResult run = kata("synth --from " + dir + "/punch.trc --seed " + std::to_string(seed) +
                                   " --occlusion 0.1 -o " + out + "/user.trc --truth " + out + "/truth.csv");
    EXPECT_EQ(run.exit_code, 0) << run.out;
    return read_whole(out + "/user.trc") + read_whole(out + "/truth.csv");
  };
  const std::string first = user(7, "a"), again = user(7, "b"), other = user(8, "c");
  EXPECT_FALSE(first.empty());
  EXPECT_EQ(first, again);
  EXPECT_NE(first, other);
}

TEST(CliSynth, UserOptionsNeedAnActor) {
  const std::string dir = temp_dir();
  for (const char* option : {"--seed 2", "--body-scale 0.9", "--range 0.5", "--warp 0.1", "--lag 0.3", "--noise 1",
                             "--occlusion 0.1", "--truth x.csv", "--skeleton /dev/null"}) {
    const CommandResult run = kata(std::string("synth ") + option + " -o " + dir + "/x.trc");
    EXPECT_NE(run.exit_code, 0) << option;
    EXPECT_NE(run.out.find("requires --from"), std::string::npos) << option << run.out;
  }
  const CommandResult both = kata("synth --from " + dir + "/x.trc --repetitions 2 -o " + dir + "/y.trc");
  EXPECT_NE(both.exit_code, 0);
  EXPECT_NE(both.out.find("excludes"), std::string::npos) << both.out;
  const CommandResult bad_range = kata("synth --from " + dir + "/x.trc --range 1.5 -o " + dir + "/y.trc");
  EXPECT_NE(bad_range.exit_code, 0);
}

TEST(CliHelp, SynthHelpDescribesBothModes) {
  const CommandResult run = kata("synth --help");
  ASSERT_EQ(run.exit_code, 0);
  for (const char* text : {"Without --from: the embedded actor", "With --from ACTOR: a synthetic user", "--truth",
                           "user_frame,actor_frame", "-1 during the lag", "--body-scale", "--range", "--warp", "--lag",
                           "--noise", "--occlusion", "--seed", "--skeleton"}) {
    EXPECT_NE(run.out.find(text), std::string::npos) << text;
  }
}

// A synthetic actor (the embedded punch at 30 Hz), tables trained on two synthetic
// users of it, and a third user with sensor noise and its ground truth: what `kata eval`
// runs on in the tests below. Made once per process.
struct EvalFixture {
  std::string dir, tables, user, truth;
  std::size_t user_frames = 0;
};

const EvalFixture& eval_fixture() {
  static const EvalFixture f = [] {
    EvalFixture e;
    e.dir = temp_dir() + "/eval";
    std::filesystem::create_directories(e.dir);
    const auto run = [](const std::string& arguments) {
      const CommandResult r = kata(arguments);
      EXPECT_EQ(r.exit_code, 0) << arguments << "\n" << r.out;
    };
    run("synth --rate 30 -o " + e.dir + "/punch.trc");
    run("synth --from " + e.dir + "/punch.trc --seed 1 -o " + e.dir + "/u1.trc");
    run("synth --from " + e.dir + "/punch.trc --seed 2 -o " + e.dir + "/u2.trc");
    run("synth --from " + e.dir + "/punch.trc --seed 3 --noise 10 -o " + e.dir + "/u3.trc --truth " + e.dir +
        "/u3_truth.csv");
    {
      std::ofstream plan(e.dir + "/punch.toml");
      // Synthetic users' truth is the phase of the actor's motion (they reach 60 % as far):
      // paired by phase, as that truth is (training's default pairs by pose).
      plan << "rate_hz = 30\nalign = \"dtw\"\n[alignment]\npair_by = \"phase\"\n[[motion]]\nname = \"punch\"\n"
           << "actor = { file = \"punch.trc\" }\nusers = [ { file = \"u1.trc\" }, { file = \"u2.trc\" } ]\n";
    }
    run("train " + e.dir + "/punch.toml -o " + e.dir + "/punch.tables");
    e.tables = e.dir + "/punch.tables";
    e.user = e.dir + "/u3.trc";
    e.truth = e.dir + "/u3_truth.csv";
    e.user_frames = inspect_json(e.user)["frames"].get<std::size_t>();
    return e;
  }();
  return f;
}

TEST(CliEval, HelpSaysWhatIsMeasuredAndTheOptions) {
  const CommandResult run = kata("eval --help");
  ASSERT_EQ(run.exit_code, 0) << run.out;
  for (const char* text : {"--tables",
                           "--input",
                           "--sequence",
                           "--truth",
                           "--json",
                           "--out",
                           "--noise-mm",
                           "--seed",
                           "--recogniser",
                           "--retriever",
                           "--motion",
                           "--skeleton",
                           "one_pass_dp",
                           "smoothed",
                           "nearest",
                           "predicted",
                           "user_frame,actor_frame",
                           "frame,motion (name),primitive",
                           "backward jumps",
                           "p50, p99, max"}) {
    EXPECT_NE(run.out.find(text), std::string::npos) << text << "\n" << run.out;
  }
}

TEST(CliEval, BadArgumentsAreRefusedWithOneLine) {
  const EvalFixture& f = eval_fixture();
  const auto refused = [](const std::string& arguments, const std::string& message) {
    const CommandResult run = kata(arguments);
    EXPECT_NE(run.exit_code, 0) << arguments;
    EXPECT_NE(run.out.find(message), std::string::npos) << arguments << "\n" << run.out;
  };
  refused("eval --input " + f.user, "--tables is required");
  refused("eval --tables " + f.tables, "--input or --sequence");
  refused("eval --tables " + f.tables + " --input " + f.user + " --sequence " + f.truth, "excludes");
  refused("eval --tables " + f.tables + " --sequence " + f.truth + " --truth " + f.truth, "requires --input");
  refused("eval --tables " + f.tables + " --input " + f.user + " --recogniser fastest", "--recogniser");
  refused("eval --tables " + f.tables + " --input " + f.user + " --retriever best", "--retriever");
  refused("eval --tables " + f.tables + " --input " + f.user + " --out " + f.dir + "/x.txt", "--out must end in .csv");
  refused("eval --tables " + f.tables + " --input " + f.user + " --motion kick",
          "no motion 'kick' in the tables (motions: punch)");
  // Data errors: exit 1 and one line naming the file.
  const CommandResult not_tables = kata("eval --tables " + f.user + " --input " + f.user);
  EXPECT_EQ(not_tables.exit_code, 1) << not_tables.out;
  EXPECT_EQ(not_tables.out.rfind("kata: error: " + f.user, 0), 0u) << not_tables.out;
  EXPECT_EQ(std::count(not_tables.out.begin(), not_tables.out.end(), '\n'), 1) << not_tables.out;
  {
    std::ofstream(f.dir + "/short_truth.csv") << "user_frame,actor_frame\n0,-1\n1,0.5\n";
    std::ofstream(f.dir + "/bad_truth.csv") << "user_frame,actor_frame\n0,-1\n2,0.5\n";
  }
  const CommandResult short_truth =
      kata("eval --tables " + f.tables + " --input " + f.user + " --truth " + f.dir + "/short_truth.csv");
  EXPECT_EQ(short_truth.exit_code, 1);
  EXPECT_NE(short_truth.out.find("short_truth.csv: 2 rows, but the recording has " + std::to_string(f.user_frames) +
                                 " frames"),
            std::string::npos)
      << short_truth.out;
  EXPECT_NE(short_truth.out.find("--truth-rate HZ"), std::string::npos) << short_truth.out;
  const CommandResult bad_truth =
      kata("eval --tables " + f.tables + " --input " + f.user + " --truth " + f.dir + "/bad_truth.csv");
  EXPECT_EQ(bad_truth.exit_code, 1);
  EXPECT_NE(bad_truth.out.find("bad_truth.csv"), std::string::npos) << bad_truth.out;
  EXPECT_NE(bad_truth.out.find("user_frame 2 where 1 comes next"), std::string::npos) << bad_truth.out;
  {
    std::ofstream(f.dir + "/typo.toml") << "[[play]]\nmotion = \"punch\"\nfiel = \"u3.trc\"\n";
    std::ofstream(f.dir + "/unknown_motion.toml") << "[[play]]\nmotion = \"kick\"\nfile = \"u3.trc\"\n";
    std::ofstream(f.dir + "/skeleton_trc.toml")
        << "[[play]]\nmotion = \"punch\"\nfile = \"u3.trc\"\nskeleton = \"a.asf\"\n";
  }
  refused("eval --tables " + f.tables + " --sequence " + f.dir + "/typo.toml",
          "typo.toml: play[0]: unknown key 'fiel'");
  refused("eval --tables " + f.tables + " --sequence " + f.dir + "/unknown_motion.toml",
          "unknown_motion.toml: play[0].motion: no motion 'kick' in the tables");
  refused("eval --tables " + f.tables + " --sequence " + f.dir + "/skeleton_trc.toml", "belongs to an .amc file only");
  refused("eval --tables " + f.tables + " --input " + f.user + " --truth-rate 30", "--truth-rate requires --truth");
  refused("eval --tables " + f.tables + " --input " + f.user + " --reset-each-play",
          "--reset-each-play requires --sequence");
  refused("eval --tables " + f.tables + " --input " + f.user + " --truth " + f.truth + " --truth-rate 0",
          "--truth-rate");
  {
    std::ofstream(f.dir + "/truth_frames.toml")
        << "[[play]]\nmotion = \"punch\"\nfile = \"u3.trc\"\ntruth = \"u3_truth.csv\"\n"
        << "frames = [0, 10]\n";
    std::ofstream(f.dir + "/rate_alone.toml")
        << "[[play]]\nmotion = \"punch\"\nfile = \"u3.trc\"\ntruth_rate_hz = 30\n";
  }
  refused("eval --tables " + f.tables + " --sequence " + f.dir + "/truth_frames.toml",
          "truth_frames.toml: play[0].truth: cannot be combined with frames");
  refused("eval --tables " + f.tables + " --sequence " + f.dir + "/rate_alone.toml",
          "rate_alone.toml: play[0].truth_rate_hz: belongs to a truth");
  // A range past the file's end was once cut short in silence.
  {
    std::ofstream(f.dir + "/past_end.toml")
        << "[[play]]\nmotion = \"punch\"\nfile = \"u3.trc\"\nframes = [0, 100000]\n";
  }
  refused("eval --tables " + f.tables + " --sequence " + f.dir + "/past_end.toml",
          "u3.trc: frames = [0, 100000] reach past its end: it has ");
}

TEST(CliEval, AnInputWithoutALabelTheTablesNeedIsRefusedNamingIt) {
  const EvalFixture& f = eval_fixture();
  const std::vector<std::string> labels = inspect_json(f.user)["labels"].get<std::vector<std::string>>();
  ASSERT_GT(labels.size(), 3u);
  // Every marker but the first.
  std::string keep;
  for (std::size_t i = 1; i < labels.size(); ++i) keep += (keep.empty() ? "" : ",") + labels[i];
  const std::string cut = f.dir + "/cut.trc";
  ASSERT_EQ(kata("convert " + f.user + " --markers " + keep + " -o " + cut).exit_code, 0);
  const CommandResult run = kata("eval --tables " + f.tables + " --input " + cut);
  EXPECT_EQ(run.exit_code, 1) << run.out;
  EXPECT_NE(run.out.find(cut + ": no marker '" + labels[0] + "', which the tables' user markers need"),
            std::string::npos)
      << run.out;
  EXPECT_EQ(std::count(run.out.begin(), run.out.end(), '\n'), 1) << run.out;
}

TEST(CliEval, ReportsEveryFigureAsJsonAndWritesTheCsv) {
  const EvalFixture& f = eval_fixture();
  const std::string csv = f.dir + "/outputs.csv";
  const CommandResult run =
      kata("eval --tables " + f.tables + " --input " + f.user + " --truth " + f.truth + " --json --out " + csv);
  ASSERT_EQ(run.exit_code, 0) << run.out;
  const auto j = nlohmann::json::parse(run.out);
  EXPECT_EQ(j["schema"], "kata.eval/1");
  EXPECT_EQ(j["frames"].get<std::size_t>(), f.user_frames);
  const auto& t = j["compute_us"];
  EXPECT_GT(t["p50"].get<double>(), 0.0);
  EXPECT_LE(t["p50"].get<double>(), t["p99"].get<double>());
  EXPECT_LE(t["p99"].get<double>(), t["max"].get<double>());
  test::expect_no_allocations(j["allocations"]);
  for (const char* rule : {"pq", "nearest", "predicted"}) {
    const auto& c = j["continuity"][rule];
    ASSERT_TRUE(c.is_object()) << rule;
    EXPECT_GT(c["mean_jump_mm"].get<double>(), 0.0) << rule;
    EXPECT_GE(c["max_jump_mm"].get<double>(), c["mean_jump_mm"].get<double>()) << rule;
    EXPECT_GE(c["backward_jumps"].get<int>(), 0) << rule;
    EXPECT_GT(c["pairs"].get<std::size_t>(), f.user_frames / 2) << rule;
  }
  // One motion in the tables: its frames' true motion is known, so recognition is scored.
  for (const char* recogniser : {"instant", "one_pass_dp", "smoothed"}) {
    const auto& r = j["recognition"][recogniser];
    ASSERT_TRUE(r.is_object()) << recogniser;
    EXPECT_GE(r["accuracy"].get<double>(), 0.0);
    EXPECT_LE(r["accuracy"].get<double>(), 1.0);
    for (const char* key : {"median_delay_frames", "max_delay_frames", "spurious_switches"}) {
      EXPECT_TRUE(r.contains(key)) << recogniser << " " << key;
    }
  }
  const auto& e = j["frame_error"];
  ASSERT_TRUE(e.is_object());
  EXPECT_GE(e["frames"].get<std::size_t>(), 15u);  // every frame with a true actor frame, rests included
  EXPECT_GE(e["median"].get<double>(), 0.0);
  EXPECT_LE(e["median"].get<double>(), e["p90"].get<double>());
  EXPECT_LE(e["p90"].get<double>(), e["max"].get<double>());
  EXPECT_LT(e["median"].get<double>(), 5.0);  // a sanity bound: the truth is a frame count of ~40-frame primitives
  EXPECT_GE(e["pose_median_mm"].get<double>(), 0.0);
  EXPECT_LE(e["pose_median_mm"].get<double>(), e["pose_p90_mm"].get<double>());
  EXPECT_LE(e["pose_p90_mm"].get<double>(), e["pose_max_mm"].get<double>());
  EXPECT_EQ(j["runs"].size(), 9u);

  const std::vector<std::string> rows = read_lines(csv);
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(rows.front(),
            "frame,motion,primitive,actor_frame,estimate,score,flags,true_motion,true_actor_frame,pose_error_mm,"
            "recognised_primitive,pattern_frame,retrieved_frame");
  EXPECT_EQ(rows.size() - 1, f.user_frames);
  EXPECT_EQ(rows[1].rfind("0,", 0), 0u) << rows[1];
  // What the step weighed: a valid row inside a primitive has the recogniser's primitive,
  // its matched pattern frame and the retrieval's frame; a rest row has no retrieval.
  std::size_t inside = 0;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const std::vector<std::string_view> c = split_fields(rows[k], ',');
    ASSERT_EQ(c.size(), 13u) << rows[k];
    const int flags = std::stoi(std::string(c[6]));
    if ((flags & 1) == 0) continue;
    EXPECT_FALSE(c[10].empty()) << rows[k];
    EXPECT_FALSE(c[11].empty()) << rows[k];
    if ((flags & 32) != 0) {
      EXPECT_TRUE(c[12].empty()) << rows[k] << ": a rest has no retrieval";
    } else {
      ++inside;
      EXPECT_FALSE(c[12].empty()) << rows[k];
    }
  }
  EXPECT_GT(inside, 0u);
  EXPECT_EQ(rows.back().rfind(std::to_string(f.user_frames - 1) + ",punch,", 0), 0u) << rows.back();
}

TEST(CliEval, WithoutTruthSaysSoAndPlaysASequence) {
  const EvalFixture& f = eval_fixture();
  const CommandResult text = kata("eval --tables " + f.tables + " --input " + f.user);
  ASSERT_EQ(text.exit_code, 0) << text.out;
  EXPECT_NE(text.out.find("frame error: no ground truth given (--truth FILE)"), std::string::npos) << text.out;
  for (const char* row :
       {"continuity", "nearest", "pq", "predicted", "recognition", "instant", "one_pass_dp", "smoothed"}) {
    EXPECT_NE(text.out.find(row), std::string::npos) << row << "\n" << text.out;
  }
  {
    std::ofstream(f.dir + "/sequence.toml") << "[[play]]\nmotion = \"punch\"\nfile = \"u3.trc\"\n"
                                            << "[[play]]\nmotion = \"punch\"\nfile = \"u2.trc\"\nframes = [0, 40]\n";
  }
  const CommandResult seq =
      kata("eval --tables " + f.tables + " --sequence " + f.dir + "/sequence.toml --json --noise-mm 5 --seed 9");
  ASSERT_EQ(seq.exit_code, 0) << seq.out;
  const auto j = nlohmann::json::parse(seq.out);
  EXPECT_EQ(j["frames"].get<std::size_t>(), f.user_frames + 40);
  EXPECT_TRUE(j["frame_error"].is_null());
  EXPECT_TRUE(j["frame_error_note"].is_string());
  ASSERT_EQ(j["plays"].size(), 2u);
  EXPECT_EQ(j["plays"][1]["first_frame"].get<std::size_t>(), f.user_frames);
  EXPECT_EQ(j["plays"][1]["motion"], "punch");
  EXPECT_EQ(j["noise_mm"], 5.0);
  EXPECT_TRUE(j["recognition"]["smoothed"].is_object());
}

// The HDM05 truth files (../shared/data/truth: 30 Hz user frame -> actor frame, header
// `frame,actor_frame`) scored over the whole take, for one take and for takes played
// as new visitors one after another.
TEST_F(Cli, EvalScoresTheHdm05TruthOfAWholeTakeFramesAndPoses) {
  const std::string dir = temp_dir() + "/eval-truth";
  std::filesystem::create_directories(dir);
  const std::string kick = path("asfamc/hdm05_kickLFront");
  const auto take = [&](const char* who, const char* number) {
    return kick + "/HDM_" + who + "_kickLFront1Reps_" + number + "_120.amc";
  };
  {
    std::ofstream plan(dir + "/kick.toml");
    plan << "rate_hz = 30\n[[motion]]\nname = \"kick\"\nactor = { file = \"" << take("bd", "001") << "\", skeleton = \""
         << kick << "/HDM_bd.asf\" }\nusers = [ { file = \"" << take("dg", "013") << "\", skeleton = \"" << kick
         << "/HDM_dg.asf\" }, { file = \"" << take("dg", "014") << "\", skeleton = \"" << kick << "/HDM_dg.asf\" } ]\n";
    std::ofstream seq(dir + "/seq.toml");
    for (const char* number : {"015", "016"}) {
      seq << "[[play]]\nmotion = \"kick\"\nfile = \"" << take("dg", number) << "\"\nskeleton = \"" << kick
          << "/HDM_dg.asf\"\ntruth = \"" << test::truth_file(std::string("kick_dg") + number + "_vs_bd001.csv")
          << "\"\ntruth_rate_hz = 30\n";
    }
  }
  ASSERT_EQ(kata("train " + dir + "/kick.toml -o " + dir + "/kick.tables").exit_code, 0);
  const std::string truth = test::truth_file("kick_dg015_vs_bd001.csv");
  const std::string input = "--input " + take("dg", "015") + " --skeleton " + kick + "/HDM_dg.asf";
  // At the take's own 120 Hz the 30 Hz truth has too few rows: the error says so and how.
  const CommandResult wrong_rate = kata("eval --tables " + dir + "/kick.tables " + input + " --truth " + truth);
  EXPECT_EQ(wrong_rate.exit_code, 1) << wrong_rate.out;
  EXPECT_NE(wrong_rate.out.find("--truth-rate HZ"), std::string::npos) << wrong_rate.out;
  const CommandResult one = kata("eval --tables " + dir + "/kick.tables " + input + " --truth " + truth +
                                 " --truth-rate 30 --json --out " + dir + "/one.csv");
  ASSERT_EQ(one.exit_code, 0) << one.out;
  const auto e = nlohmann::json::parse(one.out)["frame_error"];
  const std::size_t truth_rows = read_lines(truth).size() - 1;
  EXPECT_EQ(e["frames"].get<std::size_t>() + e["wrong_motion_frames"].get<std::size_t>() +
                e["no_output_frames"].get<std::size_t>(),
            truth_rows);  // the whole take, rests included
  // Sanity bounds around what this take measures (frame median 0, pose p90 64 mm); the
  // acceptance figures over every take are EvalRealData's (docs/runtime.md, "Rests and
  // the whole take").
  EXPECT_LE(e["median"].get<double>(), 2.0);
  EXPECT_LE(e["pose_p90_mm"].get<double>(), 80.0);
  // The CSV has the truth and each frame's pose error.
  const std::vector<std::string> rows = read_lines(dir + "/one.csv");
  ASSERT_EQ(rows.size() - 1, truth_rows);
  EXPECT_EQ(rows.front(),
            "frame,motion,primitive,actor_frame,estimate,score,flags,true_motion,true_actor_frame,pose_error_mm,"
            "recognised_primitive,pattern_frame,retrieved_frame");
  EXPECT_NE(rows[1].find(",kick,0.000,0.0"), std::string::npos) << rows[1];  // at rest, the actor's first frame
  // --no-pattern-floor: the paper's retrieval alone; on this take it shows other frames.
  const CommandResult paper = kata("eval --tables " + dir + "/kick.tables " + input + " --truth " + truth +
                                   " --truth-rate 30 --no-pattern-floor --out " + dir + "/paper.csv");
  ASSERT_EQ(paper.exit_code, 0) << paper.out;
  const std::vector<std::string> paper_rows = read_lines(dir + "/paper.csv");
  ASSERT_EQ(paper_rows.size(), rows.size());
  EXPECT_NE(paper_rows, rows) << "--no-pattern-floor changed nothing";
  // Two takes, each a new visitor: the same figures pooled.
  const CommandResult two =
      kata("eval --tables " + dir + "/kick.tables --sequence " + dir + "/seq.toml --reset-each-play --json");
  ASSERT_EQ(two.exit_code, 0) << two.out;
  const auto j = nlohmann::json::parse(two.out);
  EXPECT_EQ(j["frame_error"]["frames"].get<std::size_t>(),
            truth_rows + read_lines(test::truth_file("kick_dg016_vs_bd001.csv")).size() - 1);
  EXPECT_GE(j["frame_error"]["pose_p90_mm"].get<double>(), e["pose_median_mm"].get<double>());
}

// The training report leaves each person out: tables from the others' takes, the
// person's takes played to them; one person alone has nobody to leave out.
TEST_F(Cli, TrainReportsLeaveOnePersonOutWithFrameAndPoseErrors) {
  const std::string dir = temp_dir() + "/train-lopo";
  std::filesystem::create_directories(dir);
  const std::string kick = path("asfamc/hdm05_kickLFront");
  const auto user = [&](const char* who, const char* number) {
    return "{ file = \"" + kick + "/HDM_" + who + "_kickLFront1Reps_" + number + "_120.amc\", skeleton = \"" + kick +
           "/HDM_" + who + ".asf\" }";
  };
  {
    std::ofstream plan(dir + "/two.toml");
    plan << "rate_hz = 30\n[[motion]]\nname = \"kick\"\nactor = " << user("bd", "001") << "\nusers = [ "
         << user("bk", "007") << ", " << user("bk", "008") << ", " << user("dg", "013") << " ]\n";
    std::ofstream one(dir + "/one.toml");
    one << "rate_hz = 30\n[[motion]]\nname = \"kick\"\nactor = " << user("bd", "001") << "\nusers = [ "
        << user("dg", "013") << " ]\n";
  }
  const CommandResult run = kata("train " + dir + "/two.toml -o " + dir + "/two.tables --report " + dir + "/two.json");
  ASSERT_EQ(run.exit_code, 0) << run.out;
  EXPECT_NE(run.out.find("leave one person out"), std::string::npos) << run.out;
  const auto rows = nlohmann::json::parse(read_whole(dir + "/two.json"))["leave_one_person_out"];
  ASSERT_EQ(rows.size(), 2u) << rows.dump();
  EXPECT_EQ(rows[0]["person"], "HDM_bk");
  EXPECT_EQ(rows[0]["takes"], 2);
  EXPECT_EQ(rows[0]["other_takes"], 1);
  EXPECT_EQ(rows[1]["person"], "HDM_dg");
  for (const auto& r : rows) {
    ASSERT_TRUE(r["trained"].get<bool>()) << r.dump();
    const auto& e = r["frame_error"];
    EXPECT_GT(e["frames"].get<std::size_t>(), 30u);
    EXPECT_LE(e["median"].get<double>(), e["p90"].get<double>());
    EXPECT_LE(e["pose_median_mm"].get<double>(), e["pose_p90_mm"].get<double>());
  }
  const CommandResult one = kata("train " + dir + "/one.toml -o " + dir + "/one.tables --report " + dir + "/one.json");
  ASSERT_EQ(one.exit_code, 0) << one.out;
  EXPECT_NE(one.out.find("no motion has users of two people or more"), std::string::npos) << one.out;
  EXPECT_TRUE(nlohmann::json::parse(read_whole(dir + "/one.json"))["leave_one_person_out"].empty());
  const CommandResult skipped =
      kata("train " + dir + "/two.toml -o " + dir + "/two.tables --no-leave-one-out --report " + dir + "/skip.json");
  ASSERT_EQ(skipped.exit_code, 0) << skipped.out;
  EXPECT_EQ(skipped.out.find("leave one person out"), std::string::npos) << skipped.out;
  EXPECT_TRUE(nlohmann::json::parse(read_whole(dir + "/skip.json"))["leave_one_person_out"].is_null());
}

// A sequence of real recordings of two motions (HDM05 user dg: kick, throw, kick), the
// tables trained on two other takes of each: the true switches are known, so every
// recogniser is scored.
TEST_F(Cli, EvalPlaysARealSequenceOfTwoMotionsAndScoresTheSwitches) {
  const std::string dir = temp_dir() + "/eval-real";
  std::filesystem::create_directories(dir);
  const std::string kick = path("asfamc/hdm05_kickLFront"), thr = path("asfamc/hdm05_throwBasketball");
  const auto take = [](const std::string& folder, const std::string& clip, const char* actor) {
    return "{ file = \"" + folder + "/HDM_" + actor + "_" + clip + "_120.amc\", skeleton = \"" + folder + "/HDM_" +
           actor + ".asf\" }";
  };
  {
    std::ofstream plan(dir + "/two.toml");
    plan << "rate_hz = 30\n[[motion]]\nname = \"front_kick\"\nactor = " << take(kick, "kickLFront1Reps_001", "bd")
         << "\nusers = [ " << take(kick, "kickLFront1Reps_013", "dg") << ", " << take(kick, "kickLFront1Reps_014", "dg")
         << " ]\n[[motion]]\nname = \"throw\"\nactor = " << take(thr, "throwBasketball_001", "bd") << "\nusers = [ "
         << take(thr, "throwBasketball_007", "dg") << ", " << take(thr, "throwBasketball_008", "dg") << " ]\n";
    // Paths relative to the sequence file's folder: the data folder, from dir.
    const std::string rel_kick = std::filesystem::relative(kick, dir).string();
    const std::string rel_thr = std::filesystem::relative(thr, dir).string();
    std::ofstream seq(dir + "/seq.toml");
    for (const auto& [motion, folder, clip] : {std::tuple{"front_kick", rel_kick, "kickLFront1Reps_015"},
                                               std::tuple{"throw", rel_thr, "throwBasketball_009"},
                                               std::tuple{"front_kick", rel_kick, "kickLFront1Reps_016"}}) {
      seq << "[[play]]\nmotion = \"" << motion << "\"\nfile = \"" << folder << "/HDM_dg_" << clip
          << "_120.amc\"\nskeleton = \"" << folder << "/HDM_dg.asf\"\n";
    }
  }
  const CommandResult train = kata("train " + dir + "/two.toml -o " + dir + "/two.tables");
  ASSERT_EQ(train.exit_code, 0) << train.out;
  const CommandResult run =
      kata("eval --tables " + dir + "/two.tables --sequence " + dir + "/seq.toml --json --out " + dir + "/seq.csv");
  ASSERT_EQ(run.exit_code, 0) << run.out;
  const auto j = nlohmann::json::parse(run.out);
  ASSERT_EQ(j["plays"].size(), 3u);
  std::size_t frames = 0;
  for (const auto& play : j["plays"]) {
    EXPECT_EQ(play["first_frame"].get<std::size_t>(), frames);
    frames += play["frames"].get<std::size_t>();
  }
  EXPECT_EQ(j["frames"].get<std::size_t>(), frames);
  EXPECT_EQ(j["plays"][1]["motion"], "throw");
  test::expect_no_allocations(j["allocations"]);
  for (const char* recogniser : {"instant", "one_pass_dp", "smoothed"}) {
    const auto& r = j["recognition"][recogniser];
    EXPECT_EQ(r["switches"], 2) << recogniser;
    EXPECT_GT(r["accuracy"].get<double>(), 0.5) << recogniser;
    EXPECT_LE(r["median_delay_frames"].get<double>(), r["max_delay_frames"].get<double>()) << recogniser;
  }
  const std::vector<std::string> rows = read_lines(dir + "/seq.csv");
  ASSERT_EQ(rows.size() - 1, frames);
  EXPECT_EQ(rows.front(),
            "frame,motion,primitive,actor_frame,estimate,score,flags,true_motion,recognised_primitive,pattern_frame,"
            "retrieved_frame");
  const std::size_t first_throw = j["plays"][1]["first_frame"].get<std::size_t>();
  EXPECT_NE(rows[1 + first_throw].find(",throw"), std::string::npos) << rows[1 + first_throw];  // true_motion column

  // With two motions a truth needs to know which one the input shows.
  const std::string user = dir + "/u.trc";
  ASSERT_EQ(
      kata("convert " + kick + "/HDM_dg_kickLFront1Reps_015_120.amc --skeleton " + kick + "/HDM_dg.asf -o " + user)
          .exit_code,
      0);
  {
    std::ofstream truth(dir + "/t.csv");
    truth << "user_frame,actor_frame\n";
    for (std::size_t k = 0; k < inspect_json(user)["frames"].get<std::size_t>(); ++k) truth << k << ",-1\n";
  }
  const CommandResult no_motion =
      kata("eval --tables " + dir + "/two.tables --input " + user + " --truth " + dir + "/t.csv");
  EXPECT_EQ(no_motion.exit_code, 1);
  EXPECT_NE(no_motion.out.find("say which one the input shows with --motion NAME"), std::string::npos) << no_motion.out;
  const CommandResult with_motion = kata("eval --tables " + dir + "/two.tables --input " + user + " --truth " + dir +
                                         "/t.csv --motion front_kick --json");
  ASSERT_EQ(with_motion.exit_code, 0) << with_motion.out;
  EXPECT_EQ(nlohmann::json::parse(with_motion.out)["frame_error"]["frames"], 0);  // every truth row is -1
}

TEST(CliHelp, EveryCommandHasHelp) {
  for (const char* command : {"", "demo", "inspect", "convert", "synth", "segment", "train", "eval"}) {
    const CommandResult run = kata(std::string(command) + " --help");
    EXPECT_EQ(run.exit_code, 0) << command;
    EXPECT_NE(run.out.find("Usage"), std::string::npos) << command << run.out;
  }
  EXPECT_NE(kata("").exit_code, 0);  // a command is required
}

// Exit status (README): 2 for a usage error, with `kata: error:` and where to look; 1 for
// bad data; 0 for --help and --version.
TEST(CliExit, UsageErrorsExitTwoAndSayWhereToLookDataErrorsOne) {
  const CommandResult unknown = kata("nosuch");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.out.find("kata: error: unknown command 'nosuch' (commands: demo, inspect,"), std::string::npos)
      << unknown.out;
  const CommandResult option = kata("train --bogus");
  EXPECT_EQ(option.exit_code, 2);
  EXPECT_NE(option.out.find("kata: error: The following argument was not expected: --bogus"), std::string::npos)
      << option.out;
  EXPECT_NE(option.out.find("Run 'kata train --help' for usage."), std::string::npos) << option.out;
  const CommandResult none = kata("");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.out.find("Run 'kata --help' for usage."), std::string::npos) << none.out;
  EXPECT_EQ(kata("convert --rate -3 x.c3d -o y.trc").exit_code, 2);
  EXPECT_EQ(kata("--version").exit_code, 0);
  const CommandResult data = kata("inspect /no/such.c3d");
  EXPECT_EQ(data.exit_code, 1);
  EXPECT_EQ(data.out.rfind("kata: error: ", 0), 0u) << data.out;
}

// What the command judges after parsing (a value no range states, options that do not
// go together, an output with nowhere to go) is a usage error as much as an unknown
// option: exit 2, one line naming the option, and nothing written.
TEST(CliExit, ValuesAndCombinationsACommandRefusesAreUsageErrorsToo) {
  const std::string dir = temp_dir() + "/usage";
  std::filesystem::create_directories(dir);
  const std::string take = dir + "/punch.trc";
  ASSERT_EQ(kata("synth -o " + take).exit_code, 0);
  struct Case {
    std::string arguments;
    std::string says;
  };
  const std::vector<Case> cases{
      // "nan" passes a plain range check (every comparison with NaN is false).
      {"synth -o " + dir + "/n.trc --rate nan", "--rate: 'nan' is not a number in [1, 10000]"},
      {"convert " + take + " -o " + dir + "/n.trc --rate nan", "--rate: 'nan' is not a number in (0, 10000]"},
      {"convert " + take + " -o " + dir + "/n.trc --rate 1e7", "--rate: '1e7' is not a number in (0, 10000]"},
      {"inspect " + take + " --amc-rate 0", "--amc-rate: '0' is not a number in (0, 10000]"},
      {"segment " + take + " --window 4", "--window-frames: '4' is not odd"},
      {"segment " + take + " --min-duration -1", "--min-duration-s: '-1' is not a number in [0, 60]"},
      {"convert " + take + " -o " + dir + "/n.trc --markers ''", "--markers: the list is empty"},
      {"convert " + take + " -o " + dir + "/n.trc --markers 'LFHD=,X'", "is not LABEL or LABEL=NEW_LABEL"},
      {"segment " + take + " --groups nosuch", "--groups: unknown grouping 'nosuch'"},
      // A replayed file says its rate: another one written over its frames would play
      // the take faster or slower than it was performed.
      {"record --source replay:" + take + " -o " + dir + "/r.trc --rate 30", "says its own rate, 120 Hz"},
      {"record --source replay:" + take + " -o " + dir + "/r.trc --frames 100000000000",
       "--frames: '100000000000' is not a number in [1, 1e+09]"},
      {"train " + dir + "/plan.toml -o " + dir + "/t.tables --first-s 2", "--first-s is for kata train --matrix"},
      {"train --matrix " + dir + " -o " + dir + "/t.tables", "--output is for training a plan"},
      // Both outputs are checked before any work: a bad second one leaves no first.
      {"synth --from " + take + " -o " + dir + "/u.trc --truth /no/such/dir/t.csv",
       "--truth /no/such/dir/t.csv: no directory /no/such/dir"},
      {"convert " + take + " -o /no/such/dir/n.trc", "/no/such/dir/n.trc: no directory /no/such/dir"},
      {"demo --out " + take, "--out " + take + ": not a folder"},
      {"inspect " + take + " --groups --find-groups", "--groups excludes --find-groups"},
  };
  std::ofstream(dir + "/plan.toml") << "rate_hz = 30\n";
  for (const Case& c : cases) {
    const CommandResult run = kata(c.arguments);
    EXPECT_EQ(run.exit_code, 2) << c.arguments << "\n" << run.out;
    EXPECT_EQ(run.out.rfind("kata: error: ", 0), 0u) << c.arguments << "\n" << run.out;
    EXPECT_NE(run.out.find(c.says), std::string::npos) << c.arguments << "\n" << run.out;
    EXPECT_NE(run.out.find("--help' for usage."), std::string::npos) << c.arguments << "\n" << run.out;
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/u.trc"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/n.trc"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/r.trc"));
  // A resampling that would not fit what kata holds of a recording is refused whatever
  // asked for it (here within --rate's range: 10 kHz of a long take).
  const std::string long_take = dir + "/long.trc";
  ASSERT_EQ(kata("synth -o " + long_take + " --repetitions 1000 --rate 1").exit_code, 0);  // 1601 s
  const CommandResult huge = kata("convert " + long_take + " -o " + dir + "/h.trc --rate 10000");
  EXPECT_EQ(huge.exit_code, 1) << huge.out;
  EXPECT_NE(huge.out.find("more than the 1 GiB kata holds of a recording"), std::string::npos) << huge.out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/h.trc"));
}

}  // namespace
}  // namespace kata
