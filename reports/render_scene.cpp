// Fixed-function OpenGL drawing of one frame (see render_scene.h). Geometry is
// transformed on the CPU (a few hundred vertices per frame), so the GL state is only
// the two camera matrices, depth test and blending.
#include "reports/render_scene.h"

#include <GL/gl.h>

#include <algorithm>
#include <cmath>

#include "reports/egl_context.h"

namespace gear::reports {
namespace {

constexpr double kPi = 3.141592653589793;

struct Rgb {
  double r, g, b;
};
Rgb rgb(const std::uint8_t c[3]) { return {c[0] / 255.0, c[1] / 255.0, c[2] / 255.0}; }

// light from above and in front of the default camera; shade in [0.6, 1]
const Eigen::Vector3d kLight = Eigen::Vector3d(0.3, -0.5, 1.0).normalized();
double shade(const Eigen::Vector3d& n_w) { return 0.6 + 0.4 * std::max(0.0, n_w.dot(kLight)); }

void vertex(const Eigen::Vector3d& p) { glVertex3d(p.x(), p.y(), p.z()); }

// box centred at body point c_b with half extents h, in the pose (R, p)
void draw_box(const Eigen::Matrix3d& R, const Eigen::Vector3d& p, const Eigen::Vector3d& c_b,
              const Eigen::Vector3d& h, Rgb col) {
  glBegin(GL_QUADS);
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign = -1; sign <= 1; sign += 2) {
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n[axis] = sign;
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      const double s = shade(R * n);
      glColor3d(col.r * s, col.g * s, col.b * s);
      const double us[4] = {-1, 1, 1, -1}, vs[4] = {-1, -1, 1, 1};
      for (int k = 0; k < 4; ++k) {
        Eigen::Vector3d q = c_b;
        q[axis] += sign * h[axis];
        q[u] += us[k] * h[u];
        q[v] += vs[k] * h[v];
        vertex(p + R * q);
      }
    }
  }
  glEnd();
}

// disc of radius r in the body x-y plane at body point c_b
void draw_disc(const Eigen::Matrix3d& R, const Eigen::Vector3d& p, const Eigen::Vector3d& c_b,
               double r, Rgb col, double alpha) {
  const double s = shade(R.col(2));
  glColor4d(col.r * s, col.g * s, col.b * s, alpha);
  glBegin(GL_TRIANGLE_FAN);
  vertex(p + R * c_b);
  for (int k = 0; k <= 24; ++k) {
    const double a = 2 * kPi * k / 24;
    vertex(p + R * (c_b + Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0)));
  }
  glEnd();
}

void draw_marker(const Eigen::Vector3d& c, double r, Rgb col) {
  const Eigen::Vector3d ax[3] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                 Eigen::Vector3d::UnitZ()};
  glBegin(GL_TRIANGLES);
  for (int sx = -1; sx <= 1; sx += 2)
    for (int sy = -1; sy <= 1; sy += 2)
      for (int sz = -1; sz <= 1; sz += 2) {
        const double s = shade(Eigen::Vector3d(sx, sy, sz).normalized());
        glColor3d(col.r * s, col.g * s, col.b * s);
        vertex(c + r * sx * ax[0]);
        vertex(c + r * sy * ax[1]);
        vertex(c + r * sz * ax[2]);
      }
  glEnd();
}

void load_matrix(GLenum mode, const Eigen::Matrix4d& m) {
  glMatrixMode(mode);
  glLoadMatrixd(m.data());  // Eigen's default storage is column-major, as GL expects
}

}  // namespace

Eigen::Matrix4d view_matrix(const Camera& cam) {
  const Eigen::Vector3d f = (cam.target_w - cam.eye_w).normalized();
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  if (std::abs(f.dot(up)) > 0.999) up = Eigen::Vector3d::UnitY();  // looking straight down
  const Eigen::Vector3d s = f.cross(up).normalized();
  const Eigen::Vector3d u = s.cross(f);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(cam.eye_w);
  m(1, 3) = -u.dot(cam.eye_w);
  m(2, 3) = f.dot(cam.eye_w);
  return m;
}

Eigen::Matrix4d projection_matrix(const Camera& cam, double aspect) {
  const double f = 1.0 / std::tan(cam.fov_y_rad / 2);
  const double n = cam.near_m, fa = cam.far_m;
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 0) = f / aspect;
  m(1, 1) = f;
  m(2, 2) = (fa + n) / (n - fa);
  m(2, 3) = 2 * fa * n / (n - fa);
  m(3, 2) = -1;
  return m;
}

Eigen::Vector3d project_to_pixel(const Camera& cam, int width, int height,
                                 const Eigen::Vector3d& p_w) {
  const Eigen::Vector4d clip = projection_matrix(cam, double(width) / height) * view_matrix(cam) *
                               Eigen::Vector4d(p_w.x(), p_w.y(), p_w.z(), 1);
  const Eigen::Vector3d ndc = clip.head<3>() / clip.w();
  return {(ndc.x() + 1) / 2 * width, (1 - ndc.y()) / 2 * height, ndc.z()};
}

struct SceneRenderer::Impl {
  EglContext ctx;
  DroneLook look;
  std::vector<std::uint8_t> pixels;
  Impl(int w, int h, const DroneLook& l) : ctx(w, h), look(l) {}

  void draw_ground(const Eigen::Vector3d& centre) {
    // a filled plane, pushed back in depth so the grid lines on it always win
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(1.0f, 1.0f);
    glColor3d(0.47, 0.46, 0.44);
    glBegin(GL_QUADS);
    const double big = 60;
    glVertex3d(centre.x() - big, centre.y() - big, 0);
    glVertex3d(centre.x() + big, centre.y() - big, 0);
    glVertex3d(centre.x() + big, centre.y() + big, 0);
    glVertex3d(centre.x() - big, centre.y() + big, 0);
    glEnd();
    glDisable(GL_POLYGON_OFFSET_FILL);

    // 0.5 m grid snapped to the world so it does not move with the camera
    const double step = 0.5, half = 12;
    const double x0 = std::floor((centre.x() - half) / step) * step;
    const double y0 = std::floor((centre.y() - half) / step) * step;
    glLineWidth(1.0f);
    glBegin(GL_LINES);
    for (int k = 0; k <= int(2 * half / step); ++k) {
      const double x = x0 + k * step, y = y0 + k * step;
      const bool major = std::abs(std::remainder(x, 2.0)) < 1e-6;
      const double c = major ? 0.70 : 0.56;
      glColor3d(c, c, c * 0.95);
      glVertex3d(x, y0, 0);
      glVertex3d(x, y0 + 2 * half, 0);
      const bool major_y = std::abs(std::remainder(y, 2.0)) < 1e-6;
      const double cy = major_y ? 0.70 : 0.56;
      glColor3d(cy, cy, cy * 0.95);
      glVertex3d(x0, y, 0);
      glVertex3d(x0 + 2 * half, y, 0);
    }
    glEnd();
  }

  void draw_trail(const FrameScene& sc) {
    if (!sc.trail || sc.trail->empty()) return;
    const auto& tr = *sc.trail;
    const auto by_time = [](const TrailPoint& a, double t) { return a.t_s < t; };
    const auto first = std::lower_bound(tr.begin(), tr.end(), sc.t_s - sc.trail_s, by_time);
    // about 4 px at 720 lines, at least 2
    glLineWidth(std::max(2.0f, float(ctx.height()) / 180.0f));
    glBegin(GL_LINES);
    for (auto it = first; it + 1 != tr.end() && (it + 1)->t_s <= sc.t_s + 1e-9; ++it) {
      const auto& b = *(it + 1);
      const double fade = std::clamp(1.0 - (sc.t_s - b.t_s) / sc.trail_s, 0.0, 1.0);
      const Rgb c = b.step < 0 ? Rgb{0.1, 0.1, 0.1} : rgb(kStepRgb[b.step % kStepColours]);
      glColor4d(c.r, c.g, c.b, fade);
      glVertex3f(it->p_w.x(), it->p_w.y(), it->p_w.z());
      glVertex3f(b.p_w.x(), b.p_w.y(), b.p_w.z());
    }
    glEnd();
  }

  void draw_drone(const FrameScene& sc) {
    const double s = look.scale;
    const Eigen::Matrix3d R = sc.q_wb.normalized().toRotationMatrix();
    const Eigen::Vector3d& p = sc.p_w;

    // shadow straight below (sun overhead), fades with altitude
    const double shadow_a = std::clamp(0.55 - 0.05 * p.z(), 0.15, 0.55);
    glColor4d(0.1, 0.1, 0.1, shadow_a);
    glBegin(GL_TRIANGLE_FAN);
    glVertex3d(p.x(), p.y(), 0.003);
    for (int k = 0; k <= 24; ++k) {
      const double a = 2 * kPi * k / 24, r = 1.3 * look.arm_m * s;
      glVertex3d(p.x() + r * std::cos(a), p.y() + r * std::sin(a), 0.003);
    }
    glEnd();

    // body, a nose cube in the active step's colour (heading + step at a glance), arms
    const Eigen::Vector3d body(look.body_m[0] * s / 2, look.body_m[1] * s / 2,
                               look.body_m[2] * s / 2);
    draw_box(R, p, Eigen::Vector3d::Zero(), body, rgb(kBodyRgb));
    draw_box(R, p, Eigen::Vector3d(body.x() + 0.006 * s, 0, 0),
             Eigen::Vector3d(0.006 * s, 0.012 * s, 0.009 * s),
             rgb(kStepRgb[std::max(sc.step, 0) % kStepColours]));
    const double arm = look.arm_m * s;
    for (int k = 0; k < 4; ++k) {
      // X layout: motors at ±45°, ±135°
      const double a = kPi / 4 + k * kPi / 2;
      const Eigen::Vector3d dir(std::cos(a), std::sin(a), 0);
      const Eigen::Matrix3d Ra =
          R * Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      draw_box(Ra, p, Eigen::Vector3d(arm / 2, 0, 0),
               Eigen::Vector3d(arm / 2, 0.004 * s, 0.003 * s), {0.15, 0.15, 0.17});
      // front rotors light blue, rear grey; brighter with more thrust
      const double frac = std::clamp(sc.motor_thrust_n[k] / (look.hover_thrust_n / 2), 0.0, 1.0);
      const Rgb base = dir.x() > 0 ? Rgb{0.45, 0.75, 0.95} : Rgb{0.75, 0.75, 0.78};
      draw_disc(R, p, dir * arm + Eigen::Vector3d(0, 0, 0.01 * s), look.rotor_radius_m * s, base,
                0.45 + 0.4 * frac);
    }

    // thrust axis: body z, length ∝ collective thrust (0.15 m·scale at hover, capped)
    const double f_sum = sc.motor_thrust_n.sum();
    const double len = 0.15 * s * std::min(f_sum / look.hover_thrust_n, 2.5);
    const Eigen::Vector3d a0 = p + R.col(2) * body.z(), a1 = a0 + R.col(2) * len;
    glLineWidth(3.0f);
    glColor3d(0.98, 0.82, 0.12);
    glBegin(GL_LINES);
    vertex(a0);
    vertex(a1);
    glEnd();
  }
};

SceneRenderer::SceneRenderer(int width, int height, const DroneLook& look)
    : impl_(std::make_unique<Impl>(width, height, look)) {}
SceneRenderer::~SceneRenderer() = default;
int SceneRenderer::width() const { return impl_->ctx.width(); }
int SceneRenderer::height() const { return impl_->ctx.height(); }
std::string SceneRenderer::renderer_info() const { return impl_->ctx.renderer(); }

const std::vector<std::uint8_t>& SceneRenderer::draw(const FrameScene& sc, const Camera& cam) {
  Impl& m = *impl_;
  const int w = m.ctx.width(), h = m.ctx.height();
  glViewport(0, 0, w, h);
  glClearColor(0.80f, 0.86f, 0.93f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  glDisable(GL_LIGHTING);
  glDisable(GL_CULL_FACE);
  load_matrix(GL_PROJECTION, projection_matrix(cam, double(w) / h));
  load_matrix(GL_MODELVIEW, view_matrix(cam));

  m.draw_ground(cam.target_w);
  if (sc.markers) {
    for (const auto& mk : *sc.markers)
      if (mk.t_s <= sc.t_s + 1e-9)
        draw_marker(mk.p_w.cast<double>(), 0.03 * m.look.scale, {0.85, 0.1, 0.1});
  }
  // opaque drone before the translucent trail, so the trail blends over it correctly
  m.draw_drone(sc);
  glDepthMask(GL_FALSE);
  m.draw_trail(sc);
  glDepthMask(GL_TRUE);

  m.ctx.read_rgb(m.pixels);
  return m.pixels;
}

}  // namespace gear::reports
