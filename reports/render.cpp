// Playback of a flight log through SceneRenderer into PNG frames, an MP4 and a strip.
#include "reports/render.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "reports/egl_context.h"

namespace gear::reports {
namespace fs = std::filesystem;
namespace {

// the drone's state at time t, interpolated between log samples
FrameScene interpolate(const std::vector<harness::FlightSample>& s, double t, std::size_t& hint) {
  while (hint + 1 < s.size() && s[hint + 1].t_s <= t) ++hint;
  FrameScene f;
  f.t_s = t;
  const auto& a = s[hint];
  if (hint + 1 >= s.size() || t <= a.t_s) {
    f.p_w = a.p_w;
    f.q_wb = a.q_wb;
    f.motor_thrust_n = a.motor_thrust_n;
    f.step = a.step;
    return f;
  }
  const auto& b = s[hint + 1];
  const double u = (t - a.t_s) / (b.t_s - a.t_s);
  f.p_w = a.p_w + u * (b.p_w - a.p_w);
  f.q_wb = a.q_wb.slerp(u, b.q_wb);
  f.motor_thrust_n = a.motor_thrust_n + u * (b.motor_thrust_n - a.motor_thrust_n);
  f.step = a.step;
  return f;
}

void check_options(const RenderOptions& o) {
  if (!(o.fps >= 1 && o.fps <= 240))
    throw RenderError("render: fps " + std::to_string(o.fps) + " outside [1, 240]");
  const auto side_ok = [](int px) { return px >= kMinRenderSide && px <= kMaxRenderSide; };
  if (!side_ok(o.width) || !side_ok(o.height))
    throw RenderError("render: size " + std::to_string(o.width) + "x" + std::to_string(o.height) + " outside [" +
                      std::to_string(kMinRenderSide) + ", " + std::to_string(kMaxRenderSide) + "] per side");
  if (o.width % 2 || o.height % 2)
    throw RenderError("render: size " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                      " must be even per side (MP4 encoders)");
  if (!(o.trail_s > 0)) throw RenderError("render: trail_s must be > 0");
  if (o.strip_frames < 0 || o.strip_frames > 24)
    throw RenderError("render: strip_frames outside [0, 24]");
}

}  // namespace

std::string command_text(const harness::Command& c) {
  char buf[64];
  switch (c.task) {
    case harness::Task::hover: return "hover";
    case harness::Task::flip: std::snprintf(buf, sizeof buf, "flip w = %.1f rad/s", c.scalar); break;
    case harness::Task::roll: std::snprintf(buf, sizeof buf, "roll N = %g turns", c.scalar); break;
    case harness::Task::rotate: std::snprintf(buf, sizeof buf, "rotate v = %.1f m/s", c.scalar); break;
  }
  return buf;
}

std::string hud_text(double t, int step, const harness::Command& cmd) {
  char line[128];
  std::snprintf(line, sizeof line, "t = %.2f s   step %d: %s", t, step, command_text(cmd).c_str());
  return line;
}

namespace {

// top left: time, step and the primitive flying; bottom left (legend): the trail colour
// of each step and the command marker
void draw_hud(cv::Mat& bgr, double t, int step, const harness::Command& cmd, bool legend,
              const std::vector<std::pair<int, harness::Command>>& steps) {
  const double scale = std::clamp(bgr.rows / 720.0, 0.35, 1.5);
  const cv::Scalar ink(40, 40, 40);
  cv::putText(bgr, hud_text(t, step, cmd), cv::Point(int(12 * scale), int(30 * scale)), cv::FONT_HERSHEY_SIMPLEX,
              0.7 * scale, ink, std::max(1, int(2 * scale)), cv::LINE_AA);
  if (!legend || bgr.rows < 200) return;  // no room in a thumbnail
  const int row = int(24 * scale), x0 = int(12 * scale);
  const int n = int(std::min<std::size_t>(steps.size(), kStepColours)) + 1;
  int y = bgr.rows - int(12 * scale) - row * (n - 1);
  auto text = [&](const std::string& s, int x) {
    cv::putText(bgr, s, cv::Point(x, y + int(5 * scale)), cv::FONT_HERSHEY_SIMPLEX, 0.5 * scale, ink,
                1, cv::LINE_AA);
  };
  for (int k = 0; k + 1 < n; ++k, y += row) {
    const auto* c = kStepRgb[steps[k].first % kStepColours];
    cv::line(bgr, cv::Point(x0, y), cv::Point(x0 + int(28 * scale), y), cv::Scalar(c[2], c[1], c[0]),
             std::max(2, int(4 * scale)), cv::LINE_AA);
    text("trail, step " + std::to_string(steps[k].first) + ": " + command_text(steps[k].second),
         x0 + int(36 * scale));
  }
  const int cx = x0 + int(14 * scale), r = std::max(3, int(7 * scale));  // the marker's diamond
  const cv::Point diamond[4] = {{cx, y - r}, {cx + r, y}, {cx, y + r}, {cx - r, y}};
  cv::fillConvexPoly(bgr, diamond, 4, cv::Scalar(26, 26, 217), cv::LINE_AA);
  text("where a command was issued", x0 + int(36 * scale));
}

}  // namespace

FollowCamera::FollowCamera(const std::vector<harness::FlightSample>& samples,
                           const RenderOptions& o)
    : tau_s_(o.cam_follow_tau_s), fov_y_rad_(0.8) {
  // centroid and spread of the flight
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& s : samples) c += s.p_w;
  c /= double(std::max<std::size_t>(samples.size(), 1));
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  double extent = 0;
  for (const auto& s : samples) {
    const Eigen::Vector3d d = s.p_w - c;
    cov += d.head<2>() * d.head<2>().transpose();
    extent = std::max(extent, d.norm());
  }
  // look from the side of the main horizontal direction, so loops in a vertical plane
  // are seen face on
  double az = o.cam_azimuth_rad;
  if (std::isnan(az)) {
    Eigen::Vector2d main(1, 0);
    if (cov.trace() > 1e-9) {
      // major axis of a symmetric 2×2 matrix in closed form
      const double th = 0.5 * std::atan2(2 * cov(0, 1), cov(0, 0) - cov(1, 1));
      main = Eigen::Vector2d(std::cos(th), std::sin(th));
    }
    Eigen::Vector2d side(-main.y(), main.x());
    if (side.y() > 0 || (std::abs(side.y()) < 1e-9 && side.x() > 0)) side = -side;
    az = std::atan2(side.y(), side.x());
  }
  const double el = o.cam_elevation_rad;
  dir_w_ = Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  distance_m_ = o.cam_distance_m > 0 ? o.cam_distance_m : std::clamp(1.0 * extent + 1.4, 2.0, 7.0);
  target_w_ = samples.empty() ? Eigen::Vector3d(0, 0, 2) : samples.front().p_w;
}

Camera FollowCamera::update(const Eigen::Vector3d& p_w, double dt_s) {
  if (!started_ || dt_s <= 0) {
    target_w_ = p_w;
    started_ = true;
  } else {
    target_w_ += (1 - std::exp(-dt_s / std::max(tau_s_, 1e-6))) * (p_w - target_w_);
  }
  // the lag may not carry the drone off screen: keep it within 30 % of the half height
  const double max_off = 0.3 * distance_m_ * std::tan(fov_y_rad_ / 2);
  const Eigen::Vector3d off = p_w - target_w_;
  if (off.norm() > max_off) target_w_ = p_w - off * (max_off / off.norm());
  Camera cam;
  cam.fov_y_rad = fov_y_rad_;
  cam.target_w = target_w_;
  cam.eye_w = target_w_ + distance_m_ * dir_w_;
  // never below the ground
  cam.eye_w.z() = std::max(cam.eye_w.z(), 0.3);
  return cam;
}

RenderSummary render_flight(const std::vector<harness::FlightSample>& samples,
                            const RenderOptions& o, const std::string& out_dir) {
  check_options(o);
  if (samples.empty()) throw RenderError("render: the flight log has no samples");
  const auto wall0 = std::chrono::steady_clock::now();

  // the context first: without a display nothing gets written
  SceneRenderer renderer(o.width, o.height, o.look);
  RenderSummary sum;
  sum.renderer = renderer.renderer_info();

  std::vector<TrailPoint> trail, markers;
  trail.reserve(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const auto& s = samples[i];
    trail.push_back({s.p_w.cast<float>(), float(s.t_s), s.step});
    if (i > 0 && s.step != samples[i - 1].step)
      markers.push_back({s.p_w.cast<float>(), float(s.t_s), s.step});
  }

  const double t0 = samples.front().t_s, t1 = samples.back().t_s;
  const double span_frames = (t1 - t0) * o.fps;
  if (!(span_frames >= 0) || span_frames + 1 > double(kMaxRenderFrames)) {
    char what[160];
    std::snprintf(what, sizeof what, "the flight log covers %.2f s, %.0f frames at %g fps", t1 - t0,
                  std::floor(span_frames) + 1, o.fps);
    throw RenderError("render: " + std::string(what) + ": more than the " + std::to_string(kMaxRenderFrames) +
                      " frames one render writes (lower --fps or cut the log)");
  }
  const int n_frames = 1 + int(std::floor(span_frames + 1e-9));
  sum.flight_s = t1 - t0;

  // outputs; removed again if anything fails half way
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw RenderError("render: cannot create " + out_dir + ": " + ec.message());
  const fs::path dir(out_dir);
  std::vector<fs::path> created;
  struct Cleanup {
    std::vector<fs::path>& paths;
    bool armed = true;
    ~Cleanup() {
      if (!armed) return;
      std::error_code e;
      for (const auto& p : paths) fs::remove_all(p, e);
    }
  } cleanup{created};

  if (o.write_frames) {
    const fs::path frames = dir / "frames";
    if (!fs::exists(frames)) created.push_back(frames);
    fs::create_directories(frames, ec);
    if (ec) throw RenderError("render: cannot create " + frames.string() + ": " + ec.message());
    sum.frames_dir = frames.string();
  }
  cv::VideoWriter video;
  const fs::path video_path = dir / "flight.mp4";
  if (o.write_video) {
    created.push_back(video_path);
    // H.264 where the FFmpeg backend has an encoder for it, else MPEG-4 Part 2, said so
    video.open(video_path.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('a', 'v', 'c', '1'),
               o.fps, cv::Size(o.width, o.height));
    sum.codec = "avc1";
    if (!video.isOpened()) {
      video.open(video_path.string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), o.fps,
                 cv::Size(o.width, o.height));
      sum.codec = "mp4v";
      sum.codec_note = "no H.264 ('avc1') encoder in OpenCV's FFmpeg backend here: wrote MPEG-4 Part 2 ('mp4v')";
    }
    if (!video.isOpened())
      throw RenderError("render: OpenCV cannot open an 'avc1' or 'mp4v' writer for " +
                        video_path.string() + " (is OpenCV built with FFmpeg?)");
  }

  // strip tiles at the centres of equal time bins
  std::vector<int> strip_at;
  for (int k = 0; k < o.strip_frames; ++k)
    strip_at.push_back(std::min(n_frames - 1, int((k + 0.5) * n_frames / o.strip_frames)));
  std::vector<cv::Mat> tiles;

  FollowCamera follow(samples, o);
  std::size_t hint = 0;
  std::vector<std::pair<int, harness::Command>> steps;  // each step's first command, for the legend
  for (const auto& smp : samples)
    if (steps.empty() || steps.back().first != smp.step) steps.push_back({smp.step, smp.cmd});
  cv::Mat bgr(o.height, o.width, CV_8UC3);
  char name[64];
  for (int k = 0; k < n_frames; ++k) {
    const double t = t0 + k / o.fps;
    FrameScene sc = interpolate(samples, t, hint);
    sc.trail = &trail;
    sc.markers = &markers;
    sc.trail_s = o.trail_s;
    const Camera cam = follow.update(sc.p_w, k == 0 ? 0.0 : 1.0 / o.fps);
    const std::vector<std::uint8_t>& rgb = renderer.draw(sc, cam);
    const cv::Mat rgb_mat(o.height, o.width, CV_8UC3, const_cast<std::uint8_t*>(rgb.data()));
    cv::cvtColor(rgb_mat, bgr, cv::COLOR_RGB2BGR);
    draw_hud(bgr, t - t0, sc.step, samples[std::min(hint, samples.size() - 1)].cmd, o.legend, steps);
    if (o.write_frames) {
      std::snprintf(name, sizeof name, "frame_%05d.png", k);
      const fs::path p = dir / "frames" / name;
      if (!cv::imwrite(p.string(), bgr)) throw RenderError("render: cannot write " + p.string());
    }
    if (o.write_video) video.write(bgr);
    if (std::find(strip_at.begin(), strip_at.end(), k) != strip_at.end()) {
      cv::Mat tile;
      const int tw = std::max(2, o.width * o.strip_height / o.height);
      cv::resize(bgr, tile, cv::Size(tw, o.strip_height), 0, 0, cv::INTER_AREA);
      tiles.push_back(tile);
    }
  }
  sum.frames = n_frames;

  if (o.write_video) {
    video.release();
    // a file a person can watch: decode it back and count the frames
    cv::VideoCapture cap(video_path.string());
    if (!cap.isOpened())
      throw RenderError("render: wrote " + video_path.string() + " but cannot open it again");
    cv::Mat f;
    while (cap.read(f)) {
      if (f.cols != o.width || f.rows != o.height)
        throw RenderError("render: " + video_path.string() + " decodes to " +
                          std::to_string(f.cols) + "x" + std::to_string(f.rows));
      ++sum.video_frames_read;
    }
    if (sum.video_frames_read != n_frames)
      throw RenderError("render: wrote " + std::to_string(n_frames) + " frames to " +
                        video_path.string() + " but decoded " +
                        std::to_string(sum.video_frames_read));
    sum.video_path = video_path.string();
  }

  if (!tiles.empty()) {
    const fs::path strip_path = dir / "strip.png";
    created.push_back(strip_path);
    std::vector<cv::Mat> row;
    for (std::size_t i = 0; i < tiles.size(); ++i) {
      if (i) row.push_back(cv::Mat(o.strip_height, 3, CV_8UC3, cv::Scalar(255, 255, 255)));
      row.push_back(tiles[i]);
    }
    cv::Mat strip;
    cv::hconcat(row, strip);
    if (!cv::imwrite(strip_path.string(), strip))
      throw RenderError("render: cannot write " + strip_path.string());
    sum.strip_path = strip_path.string();
  }

  cleanup.armed = false;
  sum.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return sum;
}

}  // namespace gear::reports
