// Tests of reports/render.cpp: a short synthetic flight becomes frames, an MP4 that
// decodes back frame for frame (H.264, else mp4v said so), and a strip; frames only on
// request; the HUD text and the legend; the follow camera keeps the drone in view; bad
// options write nothing.
#include "reports/render.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "reports/egl_context.h"

namespace gear::reports {
namespace {

namespace fs = std::filesystem;

// a 3 m/s circle of radius 1.2 m at 2.5 m altitude, two steps
std::vector<harness::FlightSample> circle_flight(double seconds) {
  std::vector<harness::FlightSample> out;
  for (int i = 0; i * 0.01 <= seconds + 1e-9; ++i) {
    harness::FlightSample s;
    s.t_s = i * 0.01;
    const double a = 2.5 * s.t_s;
    s.p_w = {1.2 * std::cos(a), 1.2 * std::sin(a), 2.5};
    s.q_wb = Eigen::Quaterniond(Eigen::AngleAxisd(a + M_PI, Eigen::Vector3d::UnitZ()));
    s.motor_thrust_n.setConstant(1.2);
    s.step = s.t_s < seconds / 2 ? 0 : 1;
    out.push_back(s);
  }
  return out;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(GEAR_BINARY_DIR) / "render_test_out" / name;
  fs::remove_all(d);
  return d;
}

TEST(FollowCamera, KeepsTheDroneNearTheImageCentre) {
  const auto flight = circle_flight(4.0);
  RenderOptions o;
  FollowCamera follow(flight, o);
  const int w = 320, h = 180;
  for (std::size_t i = 0; i < flight.size(); i += 2) {
    const Camera cam = follow.update(flight[i].p_w, i == 0 ? 0.0 : 0.02);
    const Eigen::Vector3d px = project_to_pixel(cam, w, h, flight[i].p_w);
    ASSERT_GT(px.x(), 0.2 * w) << "t = " << flight[i].t_s;
    ASSERT_LT(px.x(), 0.8 * w) << "t = " << flight[i].t_s;
    ASSERT_GT(px.y(), 0.2 * h) << "t = " << flight[i].t_s;
    ASSERT_LT(px.y(), 0.8 * h) << "t = " << flight[i].t_s;
  }
}

TEST(RenderFlight, FramesVideoAndStrip) {
  const fs::path dir = fresh_dir("ok");
  RenderOptions o;
  o.width = 96;
  o.height = 64;
  o.fps = 20;
  o.strip_frames = 3;
  o.strip_height = 32;
  o.write_frames = true;  // on request only
  RenderSummary s;
  try {
    s = render_flight(circle_flight(0.5), o, dir.string());
  } catch (const RenderError& e) {
    if (std::string(e.what()).find("no EGL display") != std::string::npos)
      GTEST_SKIP() << "no EGL display can be opened on this machine: " << e.what();
    throw;
  }
  EXPECT_EQ(s.frames, 11);  // 0.5 s at 20 fps, both ends
  EXPECT_TRUE(fs::exists(dir / "frames" / "frame_00000.png"));
  EXPECT_TRUE(fs::exists(dir / "frames" / "frame_00010.png"));
  EXPECT_FALSE(fs::exists(dir / "frames" / "frame_00011.png"));
  EXPECT_EQ(s.video_frames_read, 11);
  EXPECT_TRUE(fs::file_size(dir / "flight.mp4") > 0);
  EXPECT_TRUE(fs::exists(dir / "strip.png"));
  EXPECT_NEAR(s.flight_s, 0.5, 1e-9);
  // H.264 where the FFmpeg backend has it; the fallback says why
  EXPECT_TRUE(s.codec == "avc1" || s.codec == "mp4v") << s.codec;
  EXPECT_EQ(s.codec == "mp4v", !s.codec_note.empty()) << s.codec_note;
  // frames only on request
  const fs::path dir2 = fresh_dir("noframes");
  o.write_frames = false;
  const RenderSummary s2 = render_flight(circle_flight(0.5), o, dir2.string());
  EXPECT_TRUE(s2.frames_dir.empty());
  EXPECT_FALSE(fs::exists(dir2 / "frames"));
  EXPECT_EQ(s2.video_frames_read, 11);
}

// the HUD names the time, the step and the primitive with its command (Greek spelled)
TEST(RenderHud, NamesThePrimitiveAndItsCommand) {
  EXPECT_EQ(hud_text(1.234, 2, {harness::Task::flip, 5.0}), "t = 1.23 s   step 2: flip w = 5.0 rad/s");
  EXPECT_EQ(command_text({harness::Task::roll, -2}), "roll N = -2 turns");
  EXPECT_EQ(command_text({harness::Task::rotate, 2.0}), "rotate v = 2.0 m/s");
  EXPECT_EQ(command_text({harness::Task::hover, 0}), "hover");
}

// the legend draws in the bottom-left corner (one line per step and the marker) and
// --no-legend leaves it to the scene
TEST(RenderFlight, LegendDrawsItsEntries) {
  RenderOptions o;
  o.width = 640;
  o.height = 360;
  o.fps = 2;
  o.strip_frames = 0;
  o.write_video = false;
  o.write_frames = true;
  auto frame = [&](bool legend, const std::string& name) {
    o.legend = legend;
    const fs::path dir = fresh_dir(name);
    try {
      render_flight(circle_flight(1.0), o, dir.string());
    } catch (const RenderError& e) {
      if (std::string(e.what()).find("no EGL display") != std::string::npos) return cv::Mat();
      throw;
    }
    return cv::imread((dir / "frames" / "frame_00001.png").string());
  };
  const cv::Mat with = frame(true, "legend"), without = frame(false, "nolegend");
  if (with.empty()) GTEST_SKIP() << "no EGL display";
  ASSERT_EQ(with.size(), without.size());
  cv::Mat diff;
  cv::absdiff(with, without, diff);
  const cv::Rect corner(0, 360 - 100, 320, 100), rest(320, 0, 320, 260);
  EXPECT_GT(cv::countNonZero(diff(corner).reshape(1)), 200);  // legend lines and text
  EXPECT_EQ(cv::countNonZero(diff(rest).reshape(1)), 0);      // nothing else changes
  // the step-0 trail colour appears in the legend's first line
  const auto* c = kStepRgb[0];
  bool found = false;
  for (int y = corner.y; y < 360 && !found; ++y)
    for (int x = 0; x < 60 && !found; ++x) {
      const cv::Vec3b p = with.at<cv::Vec3b>(y, x);
      found = std::abs(p[2] - c[0]) < 8 && std::abs(p[1] - c[1]) < 8 && std::abs(p[0] - c[2]) < 8;
    }
  EXPECT_TRUE(found);
}

TEST(RenderFlight, BadOptionsWriteNothing) {
  const fs::path dir = fresh_dir("bad");
  RenderOptions o;
  o.width = 97;  // odd: MP4 encoders need even sizes
  o.height = 64;
  EXPECT_THROW(render_flight(circle_flight(0.2), o, dir.string()), RenderError);
  o.width = 96;
  o.fps = 0;
  EXPECT_THROW(render_flight(circle_flight(0.2), o, dir.string()), RenderError);
  EXPECT_THROW(render_flight({}, RenderOptions{}, dir.string()), RenderError);
  // a log that spans 10^9 s (two samples) is refused before any frame, not overflowed
  std::vector<harness::FlightSample> long_log = circle_flight(0.02);
  long_log.back().t_s = 1e9;
  o.fps = 50;
  try {
    render_flight(long_log, o, dir.string());
    ADD_FAILURE() << "a 1e9 s log rendered";
  } catch (const RenderError& e) {
    EXPECT_NE(std::string(e.what()).find("more than the 90000 frames"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir));
}

}  // namespace
}  // namespace gear::reports
