#include <unistd.h>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "engine/io/csv.hpp"
#include "engine/io/input_error.hpp"
#include "engine/io/trc.hpp"
#include "platform/linux/atomic_file.hpp"

namespace kata {
namespace {

std::string temp_path(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("kata-test-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Random positions with awkward values (tiny, large, negative) and some gaps.
Recording random_recording(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> coordinate(-5000.0f, 5000.0f);
  MarkerLayout layout;
  layout.labels = {"LFHD", "RFHD", "male:C7", "T10"};
  Recording r(layout, 120.0);
  for (int f = 0; f < 50; ++f) {
    std::vector<Vec3f> p;
    std::vector<bool> v;
    for (int m = 0; m < 4; ++m) {
      // z first: the order of engine/synth/ordered_draws.hpp, the same on every target.
      const float z = coordinate(rng), y = coordinate(rng) * 1e-6f, x = coordinate(rng);
      p.emplace_back(x, y, z);
      v.push_back(rng() % 7 != 0);
    }
    r.append_frame(p, v);
  }
  return r;
}

TEST(Trc, WriteThenReadIsTheSameRecordingBitForBit) {
  const Recording original = random_recording(7);
  const std::string path = temp_path("round.trc");
  write_file_atomically(path, format_trc(original, path));
  const Recording back = read_trc(path);
  ASSERT_EQ(back.frame_count(), original.frame_count());
  ASSERT_EQ(back.layout().labels, original.layout().labels);
  EXPECT_DOUBLE_EQ(back.rate_hz(), original.rate_hz());
  for (std::size_t f = 0; f < original.frame_count(); ++f) {
    for (std::size_t m = 0; m < original.marker_count(); ++m) {
      ASSERT_EQ(back.valid(f, m), original.valid(f, m));
      if (original.valid(f, m)) {
        ASSERT_EQ(back.position(f, m), original.position(f, m)) << f << " " << m;
      }
    }
  }
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp-" + std::to_string(::getpid())));
}

TEST(Trc, UnitsInMetresAreConvertedToMillimetres) {
  const std::string text =
      "PathFileType\t4\t(X/Y/Z)\tm.trc\n"
      "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n"
      "60\t60\t2\t1\tm\n"
      "Frame#\tTime\tA\t\t\n"
      "\t\tX1\tY1\tZ1\n"
      "\n"
      "1\t0\t1.5\t0\t-0.25\n"
      "2\t0.0166\t\t\t\n";
  const Recording r = parse_trc(text, "m.trc");
  EXPECT_DOUBLE_EQ(r.rate_hz(), 60.0);
  EXPECT_EQ(r.position(0, 0), Vec3f(1500, 0, -250));
  EXPECT_FALSE(r.valid(1, 0));
}

std::string error_of(const std::string& text) {
  try {
    parse_trc(text, "bad.trc");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Trc, MalformedFilesAreRefusedWithTheLine) {
  const std::string head = "PathFileType\t4\t(X/Y/Z)\tb.trc\nDataRate\tNumFrames\tNumMarkers\tUnits\n";
  const std::string labels = "Frame#\tTime\tA\t\t\n\t\tX1\tY1\tZ1\n";
  EXPECT_EQ(error_of("hello\n"), "bad.trc:1: not a TRC file (no PathFileType line)");
  EXPECT_EQ(error_of(head + "0\t1\t1\tmm\n" + labels), "bad.trc:3: DataRate must be a positive rate in Hz");
  EXPECT_EQ(error_of(head + "30\t1\t1\tinch\n" + labels), "bad.trc:3: unknown Units 'inch' (expected mm, cm or m)");
  EXPECT_EQ(error_of(head + "30\t1\t2\tmm\n" + labels),
            "bad.trc:4: NumMarkers is 2 but the label line names 1 markers");
  EXPECT_EQ(error_of(head + "30\t1\t1\tmm\n" + labels + "1\t0\t1\t2\n"), "bad.trc:6: row has 4 fields, expected 5");
  EXPECT_EQ(error_of(head + "30\t1\t1\tmm\n" + labels + "1\t0\t1\tx\t3\n"),
            "bad.trc:6: expected a number for a coordinate, found 'x'");
  EXPECT_EQ(error_of(head + "30\t2\t1\tmm\n" + labels + "1\t0\t1\t2\t3\n"),
            "bad.trc: NumFrames is 2 but the file has 1 rows");
  EXPECT_EQ(error_of(head + "30\t99999999999\t1\tmm\n" + labels + "1\t0\t1\t2\t3\n"),
            "bad.trc: NumFrames is 99999999999 but the file has 1 rows");
}

TEST(Csv, HeaderAndRowsWithEmptyFieldsForGaps) {
  MarkerLayout layout;
  layout.labels = {"A", "B"};
  Recording r(layout, 2.0);
  r.append_frame({Vec3f(1, 2, 3), Vec3f(4, 5, 6)}, {true, false});
  r.append_frame({Vec3f(0.5f, -1, 0), Vec3f(7, 8, 9)}, {true, true});
  const std::string path = temp_path("out.csv");
  write_file_atomically(path, format_csv(r));
  EXPECT_EQ(slurp(path), "frame,time_s,A_x,A_y,A_z,B_x,B_y,B_z\n0,0,1,2,3,,,\n1,0.5,0.5,-1,0,7,8,9\n");
}

TEST(AtomicWrite, UnwritableFolderIsAClearError) {
  MarkerLayout layout;
  layout.labels = {"A"};
  Recording r(layout, 2.0);
  EXPECT_THROW(write_file_atomically("/nonexistent-folder/x.csv", format_csv(r)), InputError);
}

}  // namespace
}  // namespace kata
