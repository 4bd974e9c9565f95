// EGL surfaceless display + GL compatibility context + FBO (see egl_context.h).
#define GL_GLEXT_PROTOTYPES
#include "reports/egl_context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/gl.h>
#include <GL/glext.h>

#include <cstdio>
#include <cstring>

namespace gear::reports {
namespace {

std::string egl_error_name(EGLint e) {
  switch (e) {
    case EGL_SUCCESS:
      return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS:
      return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    default: {
      char buf[32];
      std::snprintf(buf, sizeof buf, "EGL error 0x%04x", static_cast<unsigned>(e));
      return buf;
    }
  }
}

[[noreturn]] void fail(const std::string& what) {
  const EGLint e = eglGetError();
  const std::string code = e == EGL_SUCCESS ? "" : " (" + egl_error_name(e) + ")";
  throw RenderError("offscreen rendering: " + what + code +
                    "; rendering needs EGL with the surfaceless platform, e.g. Mesa's "
                    "libegl-mesa0 + libgl1-mesa-dri (llvmpipe works without a GPU)");
}

bool has_extension(const char* list, const char* name) {
  if (!list) return false;
  const std::size_t n = std::strlen(name);
  for (const char* p = std::strstr(list, name); p; p = std::strstr(p + 1, name))
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  return false;
}

}  // namespace

struct EglContext::Impl {
  int width = 0, height = 0;
  EGLDisplay display = EGL_NO_DISPLAY;
  bool initialized = false;
  EGLContext context = EGL_NO_CONTEXT;
  GLuint fbo = 0, color = 0, depth = 0;

  ~Impl() {
    if (context != EGL_NO_CONTEXT) {
      if (fbo) glDeleteFramebuffers(1, &fbo);
      if (color) glDeleteRenderbuffers(1, &color);
      if (depth) glDeleteRenderbuffers(1, &depth);
      eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      eglDestroyContext(display, context);
    }
    if (initialized) eglTerminate(display);
  }
};

EglContext::EglContext(int width, int height) : impl_(std::make_unique<Impl>()) {
  if (width < 16 || height < 16 || width > 8192 || height > 8192)
    throw RenderError("offscreen rendering: image size " + std::to_string(width) + "x" +
                      std::to_string(height) + " outside [16, 8192] per side");
  Impl& m = *impl_;
  m.width = width;
  m.height = height;

  // surfaceless platform: no X11/Wayland server and no GPU device node needed
  const char* client_ext = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!has_extension(client_ext, "EGL_MESA_platform_surfaceless"))
    fail("no EGL display can be opened: the EGL client lacks EGL_MESA_platform_surfaceless");
  m.display = eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (m.display == EGL_NO_DISPLAY) fail("no EGL display can be opened (surfaceless platform)");
  EGLint major = 0, minor = 0;
  if (!eglInitialize(m.display, &major, &minor))
    fail("no EGL display can be opened: eglInitialize failed on the surfaceless platform");
  m.initialized = true;
  if (!has_extension(eglQueryString(m.display, EGL_EXTENSIONS), "EGL_KHR_surfaceless_context"))
    fail("the EGL display lacks EGL_KHR_surfaceless_context");

  // desktop GL, compatibility profile: fixed-function drawing keeps the renderer small
  if (!eglBindAPI(EGL_OPENGL_API)) fail("eglBindAPI(EGL_OPENGL_API) failed");
  const EGLint config_attrs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE,
                                 EGL_OPENGL_BIT, EGL_NONE};
  EGLConfig config = nullptr;
  EGLint n_configs = 0;
  eglChooseConfig(m.display, config_attrs, &config, 1, &n_configs);
  // the FBO is the render target, so a context without a config will do as well
  m.context = eglCreateContext(m.display, n_configs > 0 ? config : EGL_NO_CONFIG_KHR,
                               EGL_NO_CONTEXT, nullptr);
  if (m.context == EGL_NO_CONTEXT) fail("eglCreateContext failed");
  if (!eglMakeCurrent(m.display, EGL_NO_SURFACE, EGL_NO_SURFACE, m.context))
    fail("eglMakeCurrent (surfaceless) failed");

  glGenFramebuffers(1, &m.fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, m.fbo);
  glGenRenderbuffers(1, &m.color);
  glBindRenderbuffer(GL_RENDERBUFFER, m.color);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, m.color);
  glGenRenderbuffers(1, &m.depth);
  glBindRenderbuffer(GL_RENDERBUFFER, m.depth);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, m.depth);
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "framebuffer incomplete (status 0x%04x)",
                  static_cast<unsigned>(status));
    throw RenderError(std::string("offscreen rendering: ") + buf);
  }
  glViewport(0, 0, width, height);
}

EglContext::~EglContext() = default;

int EglContext::width() const { return impl_->width; }
int EglContext::height() const { return impl_->height; }

std::string EglContext::renderer() const {
  const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  return std::string(version ? version : "?") + " / " + (renderer ? renderer : "?");
}

void EglContext::read_rgb(std::vector<std::uint8_t>& rgb) const {
  const int w = impl_->width, h = impl_->height;
  const std::size_t row = static_cast<std::size_t>(w) * 3;
  rgb.resize(row * h);
  glFinish();
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, rgb.data());
  // bottom-up to top-down, in place
  std::vector<std::uint8_t> tmp(row);
  for (int y = 0; y < h / 2; ++y) {
    std::uint8_t* a = rgb.data() + row * y;
    std::uint8_t* b = rgb.data() + row * (h - 1 - y);
    std::memcpy(tmp.data(), a, row);
    std::memcpy(a, b, row);
    std::memcpy(b, tmp.data(), row);
  }
}

}  // namespace gear::reports
