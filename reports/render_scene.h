// One frame of the 3-D view: ground grid, the drone (body, four rotors, thrust axis,
// shadow), a fading trail coloured by sequence step, and markers where commands were
// issued. Drawn with OpenGL into an EglContext's framebuffer; the camera math is plain
// Eigen so that tests can project a world point to the pixel it must land on.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace gear::reports {

struct Camera {
  Eigen::Vector3d eye_w = Eigen::Vector3d(0, -4, 3);    // camera position, world (m)
  Eigen::Vector3d target_w = Eigen::Vector3d(0, 0, 2);  // look-at point, world (m)
  double fov_y_rad = 0.8;                               // vertical field of view
  double near_m = 0.05, far_m = 200.0;                  // clip planes (m)
};

// column-major 4×4 matrices as OpenGL expects them (z up is the camera's up)
Eigen::Matrix4d view_matrix(const Camera& cam);
Eigen::Matrix4d projection_matrix(const Camera& cam, double aspect);
// pixel (x right, y down, origin at the top-left corner) of a world point; depth in
// (-1, 1) for points between the clip planes
Eigen::Vector3d project_to_pixel(const Camera& cam, int width, int height,
                                 const Eigen::Vector3d& p_w);

// how the drone is drawn (gear_fpv proportions)
struct DroneLook {
  double scale = 3.0;                       // drawn enlarged so it reads at video size (−)
  double arm_m = 0.0745;                    // centre to motor (half the 0.149 m diagonal)
  double rotor_radius_m = 0.032;            // propeller disc radius
  double body_m[3] = {0.07, 0.045, 0.025};  // body box extents x, y, z
  double hover_thrust_n = 4.51;             // collective thrust drawn as a 0.15 m·scale axis
};

struct TrailPoint {
  Eigen::Vector3f p_w;
  float t_s;
  int step;  // sequence step active there (colour); < 0: uncoloured
};

struct FrameScene {
  double t_s = 0;
  Eigen::Vector3d p_w = Eigen::Vector3d(0, 0, 2);
  Eigen::Quaterniond q_wb = Eigen::Quaterniond::Identity();
  Eigen::Vector4d motor_thrust_n = Eigen::Vector4d::Constant(1.13);
  int step = 0;                                      // active sequence step (body accent colour)
  const std::vector<TrailPoint>* trail = nullptr;    // drawn up to the frame time
  double trail_s = 3.0;                              // trail fades to nothing over this (s)
  const std::vector<TrailPoint>* markers = nullptr;  // command issues, shown from their time on
};

// the colour of the drone's body (tests look for it), RGB 0..255
inline constexpr std::uint8_t kBodyRgb[3] = {240, 110, 20};
// step palette (trail, plots): index step % kStepColours
inline constexpr int kStepColours = 6;
inline constexpr std::uint8_t kStepRgb[kStepColours][3] = {
    {31, 119, 180}, {44, 160, 44}, {148, 103, 189}, {214, 39, 40}, {23, 190, 207}, {188, 189, 34}};

class SceneRenderer {
 public:
  // opens the offscreen context (throws RenderError when no EGL display can be opened)
  SceneRenderer(int width, int height, const DroneLook& look = {});
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  int width() const;
  int height() const;
  std::string renderer_info() const;
  // draws the frame and returns it as packed RGB, top row first (valid until next draw)
  const std::vector<std::uint8_t>& draw(const FrameScene& scene, const Camera& cam);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gear::reports
