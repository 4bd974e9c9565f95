// Offscreen OpenGL through EGL's surfaceless platform (EGL_MESA_platform_surfaceless):
// no window, no pbuffer; the context renders into its own framebuffer object. Mesa's
// llvmpipe provides it without a GPU. This header is free of EGL/GL types so that
// callers outside reports/ never see them.
//
// Forcing the failure path (for tests and to check the message): with glvnd, point the
// vendor list at nothing, e.g. `__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent gear render ...`;
// no display can then be opened and EglContext throws RenderError.
#pragma once
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace gear::reports {

// every renderer failure (no EGL display, no context, incomplete framebuffer, I/O)
struct RenderError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class EglContext {
 public:
  // opens the surfaceless display, creates a compatibility-profile GL context, makes it
  // current on this thread and binds a width × height RGBA8 + depth24 framebuffer;
  // throws RenderError saying which step failed and with which EGL error
  EglContext(int width, int height);
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  int width() const;
  int height() const;
  // "GL_VERSION / GL_RENDERER" of the context, for logs
  std::string renderer() const;
  // the framebuffer as tightly packed 8-bit RGB, top row first (OpenGL's rows are
  // bottom-up; flipped here once)
  void read_rgb(std::vector<std::uint8_t>& rgb) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gear::reports
