// Tests of reports/render_scene.cpp: a known scene drawn at low resolution lands where
// the camera math says; no EGL display gives RenderError, not a crash.
#include "reports/render_scene.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <set>

#include "reports/egl_context.h"

namespace gear::reports {
namespace {

constexpr int kW = 160, kH = 120;

// the renderer, or a skip with the reason when this machine has no EGL display at all
std::unique_ptr<SceneRenderer> open_or_skip(std::string& why) {
  try {
    // the scene is laid out for this drone size (the rotor discs clear the body centre)
    DroneLook look;
    look.scale = 2.0;
    return std::make_unique<SceneRenderer>(kW, kH, look);
  } catch (const RenderError& e) {
    why = e.what();
    return nullptr;
  }
}

struct Px {
  int r, g, b;
};
Px pixel(const std::vector<std::uint8_t>& rgb, int x, int y) {
  const std::size_t i = (static_cast<std::size_t>(y) * kW + x) * 3;
  return {rgb[i], rgb[i + 1], rgb[i + 2]};
}

// the body colour under some shade factor in [0.6, 1] (render_scene.cpp's lighting)
bool is_body(Px c) {
  const double s = c.r / double(kBodyRgb[0]);
  if (s < 0.55 || s > 1.02) return false;
  return std::abs(c.g - s * kBodyRgb[1]) < 8 && std::abs(c.b - s * kBodyRgb[2]) < 8;
}

Camera side_camera() {
  Camera cam;
  cam.eye_w = {0.0, -3.0, 2.6};
  cam.target_w = {0.0, 0.0, 2.0};
  return cam;
}

TEST(Projection, TargetLandsAtImageCentre) {
  const Camera cam = side_camera();
  const Eigen::Vector3d px = project_to_pixel(cam, kW, kH, cam.target_w);
  EXPECT_NEAR(px.x(), kW / 2.0, 1e-9);
  EXPECT_NEAR(px.y(), kH / 2.0, 1e-9);
  // a point above the target is higher in the image (smaller y); one to the right (+x,
  // seen from −y) is further right
  EXPECT_LT(project_to_pixel(cam, kW, kH, cam.target_w + Eigen::Vector3d(0, 0, 0.3)).y(),
            kH / 2.0 - 5);
  EXPECT_GT(project_to_pixel(cam, kW, kH, cam.target_w + Eigen::Vector3d(0.3, 0, 0)).x(),
            kW / 2.0 + 5);
}

TEST(SceneRenderer, DroneColourAtItsProjectedCentre) {
  std::string why;
  auto r = open_or_skip(why);
  if (!r) GTEST_SKIP() << "no EGL display can be opened on this machine: " << why;

  const Camera cam = side_camera();
  // two drone positions: the body colour follows the projection, and leaves the old spot
  const Eigen::Vector3d spots[2] = {{0.0, 0.0, 2.0}, {0.6, 0.2, 2.3}};
  for (int k = 0; k < 2; ++k) {
    FrameScene sc;
    sc.p_w = spots[k];
    sc.q_wb = Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()));
    const std::vector<std::uint8_t>& rgb = r->draw(sc, cam);
    ASSERT_EQ(rgb.size(), std::size_t(kW) * kH * 3);
    const Eigen::Vector3d c = project_to_pixel(cam, kW, kH, spots[k]);
    const int cx = int(c.x()), cy = int(c.y());
    ASSERT_TRUE(cx > 2 && cx < kW - 3 && cy > 2 && cy < kH - 3);
    const Px at = pixel(rgb, cx, cy);
    EXPECT_TRUE(is_body(at)) << "spot " << k << " pixel (" << cx << ", " << cy << ") = " << at.r
                             << " " << at.g << " " << at.b;
    const Eigen::Vector3d o = project_to_pixel(cam, kW, kH, spots[1 - k]);
    const Px other = pixel(rgb, int(o.x()), int(o.y()));
    EXPECT_FALSE(is_body(other)) << "body colour where the drone is not (spot " << k << ")";

    // not blank: the sky at the top, the ground at the bottom, many colours in between
    const Px sky = pixel(rgb, 2, 2);
    EXPECT_EQ(sky.r, 204);
    EXPECT_EQ(sky.g, 219);
    EXPECT_EQ(sky.b, 237);
    const Px ground = pixel(rgb, kW / 2, kH - 2);
    EXPECT_LT(ground.b, 190);
    std::set<int> colours;
    for (std::size_t i = 0; i < rgb.size(); i += 3)
      colours.insert(rgb[i] << 16 | rgb[i + 1] << 8 | rgb[i + 2]);
    EXPECT_GT(colours.size(), 8u);
  }
}

TEST(SceneRenderer, TrailAndMarkersAreDrawn) {
  std::string why;
  auto r = open_or_skip(why);
  if (!r) GTEST_SKIP() << "no EGL display can be opened on this machine: " << why;

  const Camera cam = side_camera();
  // a horizontal trail left of the drone in step 0's colour, a marker on it
  std::vector<TrailPoint> trail;
  for (int i = 0; i <= 20; ++i)
    trail.push_back({Eigen::Vector3f(-1.0f + 0.04f * i, 0, 2.0f), 0.05f * i, 0});
  std::vector<TrailPoint> markers{{Eigen::Vector3f(-0.9f, 0, 2.0f), 0.1f, 1}};
  FrameScene sc;
  sc.t_s = 1.0;
  sc.p_w = {0.4, 0, 2.0};
  sc.trail = &trail;
  sc.markers = &markers;
  const std::vector<std::uint8_t>& rgb = r->draw(sc, cam);
  // the newest trail segment is nearly opaque in kStepRgb[0] over the sky
  const Eigen::Vector3d t = project_to_pixel(cam, kW, kH, {-0.22, 0, 2.0});
  const Px tp = pixel(rgb, int(t.x()), int(t.y()));
  EXPECT_LT(tp.r, 110) << tp.r << " " << tp.g << " " << tp.b;
  EXPECT_GT(tp.b, tp.r + 40);
  // the marker is red
  const Eigen::Vector3d m = project_to_pixel(cam, kW, kH, {-0.9, 0, 2.0});
  const Px mp = pixel(rgb, int(m.x()), int(m.y()));
  EXPECT_GT(mp.r, 110) << mp.r << " " << mp.g << " " << mp.b;
  EXPECT_LT(mp.g, 60);
}

// glvnd reads its vendor list on first use, so the child process (a fresh exec of this
// binary under the threadsafe death-test style) sees the override and finds no EGL
TEST(SceneRendererDeathTest, NoEglDisplayIsAClearError) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        setenv("__EGL_VENDOR_LIBRARY_FILENAMES", "/nonexistent/egl_vendor.json", 1);
        try {
          SceneRenderer r(64, 64);
          std::fprintf(stderr, "opened a display\n");
          std::exit(0);
        } catch (const RenderError& e) {
          std::fprintf(stderr, "%s\n", e.what());
          std::exit(3);
        }
      },
      ::testing::ExitedWithCode(3), "no EGL display can be opened");
}

}  // namespace
}  // namespace gear::reports
