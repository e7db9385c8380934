// The picture module of `kata display` and `kata render`: strokes cover what they
// should and nothing else, text leaves ink, PNG files round-trip pixel for pixel and
// bad ones are refused by name, the actor's stick figure lands in its panel and an
// index beyond the tables is refused.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include "engine/io/input_error.hpp"
#include "tests/engine/runtime/step_tables.hpp"
#include "tools/picture/canvas.hpp"
#include "tools/picture/png.hpp"
#include "tools/picture/stick_figure.hpp"
#include "tools/picture/text.hpp"

namespace kata::picture {
namespace {

std::size_t pixels_of(const Canvas& c, Rgb colour) {
  std::size_t n = 0;
  for (int y = 0; y < c.height(); ++y)
    for (int x = 0; x < c.width(); ++x) n += c.at(x, y) == colour ? 1 : 0;
  return n;
}

std::size_t pixels_not(const Canvas& c, Rgb colour) {
  return static_cast<std::size_t>(c.width()) * c.height() - pixels_of(c, colour);
}

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("kata_picture_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

TEST(Canvas, AStrokeCoversItsWidthAlongItsLengthAndNothingFarFromIt) {
  Canvas c(100, 50);
  c.line(10, 25, 90, 25, 6, colour::kInk);
  EXPECT_EQ(c.at(50, 25), colour::kInk);  // the middle, fully covered
  EXPECT_EQ(c.at(50, 23), colour::kInk);
  EXPECT_EQ(c.at(50, 32), colour::kBackground);  // beyond half the width + the ramp
  EXPECT_EQ(c.at(2, 25), colour::kBackground);   // beyond the round cap
  // About length x width fully covered (80 x 6, plus the caps' half discs).
  const std::size_t full = pixels_of(c, colour::kInk);
  EXPECT_GT(full, 80u * 5u);
  EXPECT_LT(full, 86u * 7u);
}

TEST(Canvas, DrawingOutsideIsClippedAndNonFiniteIsIgnored) {
  Canvas c(20, 20);
  c.line(-100, -100, 200, 200, 4, colour::kActor);
  c.line(NAN, 0, 10, 10, 4, colour::kUser);
  c.disc(1e9, 1e9, 5, colour::kUser);
  EXPECT_EQ(c.at(10, 10), colour::kActor);
  EXPECT_EQ(pixels_of(c, colour::kUser), 0u);
  EXPECT_THROW(c.at(20, 0), std::out_of_range);
  EXPECT_THROW(Canvas(0, 10), std::invalid_argument);
}

TEST(TextRenderer, DrawsInkWithinItsAdvanceAndMeasuresTheSame) {
  TextRenderer text;
  Canvas c(200, 40);
  const double end = text.draw(c, 10, 30, "front kick 42", 16, colour::kInk);
  EXPECT_NEAR(end - 10, text.width("front kick 42", 16), 1e-9);
  EXPECT_GT(end, 60);
  EXPECT_GT(pixels_not(c, colour::kBackground), 100u);
  for (int y = 0; y < 40; ++y) EXPECT_EQ(c.at(199, y), colour::kBackground);  // nothing past the advance
  // Malformed UTF-8 is drawn, not crashed on.
  text.draw(c, 0, 30, std::string("\xC3", 1), 12, colour::kInk);
  EXPECT_THROW(TextRenderer("/nonexistent/font.ttf"), std::runtime_error);
}

TEST(Png, RoundTripsEveryPixelAndRefusesWhatIsNotAPng) {
  Canvas c(37, 19);
  c.line(0, 0, 37, 19, 3, colour::kActor);
  c.disc(30, 5, 4, colour::kUser);
  const std::string path = temp_path("round.png");
  write_png(c, path);
  EXPECT_EQ(read_png(path), c);
  std::filesystem::remove(path);

  const std::string bad = temp_path("bad.png");
  std::ofstream(bad) << "not a png at all";
  try {
    read_png(bad);
    FAIL() << "a text file was read as a PNG";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
  }
  // A PNG cut short.
  write_png(c, bad);
  std::filesystem::resize_file(bad, std::filesystem::file_size(bad) / 2);
  EXPECT_THROW(read_png(bad), InputError);
  std::filesystem::remove(bad);
  EXPECT_THROW(read_png(temp_path("missing.png")), InputError);
}

TEST(StickFigure, TheActorsPoseIsDrawnInsideItsPanelAndAFrameBeyondTheTablesIsRefused) {
  const test::StepTablesShape shape;
  const Tables tables = test::step_tables(shape);
  const StickModel model = StickModel::for_actor(tables);
  std::vector<StickBody> frames;
  for (std::size_t f = 0; f < tables.motions[0].actor_frames; ++f) frames.push_back(actor_pose(tables, model, 0, f));
  const View view = fit_view(frames, widest_azimuth_deg(frames));
  EXPECT_LT(view.h_min, view.h_max);
  Canvas c(300, 200);
  draw_body(c, frames[0], view, Panel{100, 0, 100, 200}, colour::kActor);
  std::size_t inside = 0, outside = 0;
  for (int y = 0; y < 200; ++y)
    for (int x = 0; x < 300; ++x) {
      if (c.at(x, y) == colour::kBackground) continue;
      (x >= 100 && x < 200 ? inside : outside) += 1;
    }
  EXPECT_GT(inside, 50u);
  EXPECT_EQ(outside, 0u);
  EXPECT_THROW(actor_pose(tables, model, 0, tables.motions[0].actor_frames), std::out_of_range);
  EXPECT_THROW(actor_pose(tables, model, tables.motions.size(), 0), std::out_of_range);
}

TEST(StickFigure, TheFacingOfABodyTurnsWithIt) {
  // Shoulders and thighs across +Y (left at +Y): the body faces +X; turned by 90 deg
  // about the vertical axis it faces +Y. No left/right pair: no facing.
  const StickModel model({"left_upper_arm", "right_upper_arm", "left_thigh", "right_thigh", "head"},
                         {{0}, {1}, {2}, {3}, {4}}, 5);
  const auto body = [&](double degrees) {
    const double a = degrees * std::numbers::pi / 180.0;
    const float points[5][3] = {{0, 200, 1400}, {0, -200, 1400}, {0, 100, 800}, {0, -100, 800}, {0, 0, 1700}};
    std::vector<float> xyz;
    for (const auto& p : points) {
      xyz.push_back(static_cast<float>(std::cos(a) * p[0] - std::sin(a) * p[1] + 300));
      xyz.push_back(static_cast<float>(std::sin(a) * p[0] + std::cos(a) * p[1] - 50));
      xyz.push_back(p[2]);
    }
    return model.pose(xyz.data());
  };
  EXPECT_NEAR(*model.facing_azimuth_deg({body(0)}), 0.0, 1e-6);
  EXPECT_NEAR(*model.facing_azimuth_deg({body(90)}), 90.0, 1e-6);
  EXPECT_NEAR(*model.facing_azimuth_deg({body(-135)}), -135.0, 1e-4);  // float coordinates
  const StickModel headless({"head"}, {{0}}, 1);
  const float head[3] = {0, 0, 1700};
  EXPECT_FALSE(headless.facing_azimuth_deg({headless.pose(head)}).has_value());
  EXPECT_EQ(model.group_index("left_thigh"), 2);
  EXPECT_EQ(model.group_index("tail"), -1);
}

TEST(StickFigure, AMotionIsSeenAcrossTheWayItMovesNotTheWayTheBodyIsWide) {
  // Two joints 1 m apart along X (a wide body) that move 300 mm along Y together.
  const StickModel model({"a", "b"}, {{0}, {1}}, 2);
  std::vector<StickBody> frames;
  for (int k = 0; k < 10; ++k) {
    const float y = 30.0f * static_cast<float>(k);
    const float xyz[6] = {-500, y, 1000, 500, y, 1000};
    frames.push_back(model.pose(xyz));
  }
  EXPECT_NEAR(std::fabs(widest_azimuth_deg(frames)), 0.0, 1e-6);         // the body's width
  EXPECT_NEAR(std::fabs(*motion_azimuth_deg(frames)), 90.0, 1e-6);       // the motion
  EXPECT_FALSE(motion_azimuth_deg({frames[0]}).has_value());             // one frame: no motion
  EXPECT_FALSE(motion_azimuth_deg({frames[3], frames[3]}).has_value());  // still
}

TEST(StickFigure, TheViewTransformIsWhereDrawBodyPutsAPoint) {
  const StickModel model({"head"}, {{0}}, 1);
  const float head[3] = {400, 300, 1200};
  const StickBody body = model.pose(head);
  const View view{30.0, -500, 1500, 0, 2000};
  const Panel panel{20, 10, 200, 300};
  const ViewTransform t = view_transform(view, panel);
  EXPECT_DOUBLE_EQ(t.pixels_per_mm, std::min(200.0 / 2000.0, 300.0 / 2000.0));
  EXPECT_NEAR(t.x(body.joints[0]), 20 + (400 * std::cos(std::numbers::pi / 6) + 300 * 0.5 + 500) * 0.1, 1e-9);
  EXPECT_NEAR(t.y_of_height(2000.0), 10 + (300 - 200) / 2.0, 1e-9);  // centred vertically
  EXPECT_NEAR(t.y_of_height(0.0) - t.y_of_height(1000.0), 100.0, 1e-9);
  Canvas c(260, 330);
  draw_body(c, body, view, panel, colour::kActor);
  // The head's disc (110 mm, 11 px) around the point; the marker's ink dot at its centre.
  EXPECT_EQ(c.at(static_cast<int>(t.x(body.joints[0])) + 6, static_cast<int>(t.y_of_height(1200.0))), colour::kActor);
  EXPECT_LT(c.at(static_cast<int>(t.x(body.joints[0])), static_cast<int>(t.y_of_height(1200.0))).r, 100);
  EXPECT_EQ(view_transform(View{0, 0, 0, 0, 0}, panel).pixels_per_mm, 0.0);
}

}  // namespace
}  // namespace kata::picture
