// OSMesa context + vtkGenericOpenGLRenderWindow, the GLX shims GLEW needs,
// and the start-up check of where glClear binds.
#include "offscreen_window.hpp"

#include <GL/osmesa.h>
#include <dlfcn.h>
#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkWindowToImageFilter.h>

#include <GL/gl.h>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <cerrno>
#include <fstream>
#include <vector>

#include "host/errors.hpp"
#include "host/png_tag.hpp"

// GLEW (a GLX build) fetches every entry point through glXGetProcAddressARB
// and insists on a current display; these answer it from OSMesa. They are
// exported from the executable by glx_exports.list, so never link this into
// a program that also opens real X windows.
extern "C" {
void* glXGetCurrentDisplay() {
  static char dummy_display[64];
  return dummy_display;
}
int glXQueryVersion(void*, int* major, int* minor) {
  if (major) *major = 1;
  if (minor) *minor = 4;
  return 1;
}
const char* glXGetClientString(void*, int) { return ""; }
typedef void (*mixstress_glx_proc)();
mixstress_glx_proc glXGetProcAddressARB(const unsigned char* name) {
  const char* n = reinterpret_cast<const char*>(name);
  if (std::strcmp(n, "glXGetCurrentDisplay") == 0) return reinterpret_cast<mixstress_glx_proc>(&glXGetCurrentDisplay);
  if (std::strcmp(n, "glXQueryVersion") == 0) return reinterpret_cast<mixstress_glx_proc>(&glXQueryVersion);
  if (std::strcmp(n, "glXGetClientString") == 0) return reinterpret_cast<mixstress_glx_proc>(&glXGetClientString);
  return reinterpret_cast<mixstress_glx_proc>(OSMesaGetProcAddress(n));
}
mixstress_glx_proc glXGetProcAddress(const unsigned char* name) { return glXGetProcAddressARB(name); }
}

namespace mixstress::render {

std::string check_gl_binding() {
  void* f = dlsym(RTLD_DEFAULT, "glClear");
  Dl_info info{};
  if (!f || !dladdr(f, &info) || !info.dli_fname)
    throw RunError("off-screen rendering: glClear is not defined in this process (libOSMesa not linked)");
  const std::string lib = info.dli_fname;
  if (lib.find("OSMesa") == std::string::npos)
    throw RunError("off-screen rendering: glClear resolves to " + lib +
                   ", not libOSMesa; images would be black. Link libOSMesa before the VTK libraries.");
  void* g = dlsym(RTLD_DEFAULT, "glXGetProcAddressARB");
  if (g != reinterpret_cast<void*>(&glXGetProcAddressARB))
    throw RunError("off-screen rendering: glXGetProcAddressARB is not the program's own (link with render/glx_exports.list)");
  return lib;
}

struct OffscreenWindow::Impl {
  OSMesaContext ctx = nullptr;
  std::vector<unsigned char> buffer;  // w x h x RGBA, the context's colour buffer
  int w = 0, h = 0;
  vtkNew<vtkGenericOpenGLRenderWindow> win;
  vtkNew<vtkCallbackCommand> make_current, is_current, supports, is_direct;

  static void on_make_current(vtkObject*, unsigned long, void* self, void*) {
    auto* s = static_cast<Impl*>(self);
    OSMesaMakeCurrent(s->ctx, s->buffer.data(), GL_UNSIGNED_BYTE, s->w, s->h);
  }
  static void on_is_current(vtkObject*, unsigned long, void* self, void* call) {
    *static_cast<bool*>(call) = OSMesaGetCurrentContext() == static_cast<Impl*>(self)->ctx;
  }
  static void answer_yes(vtkObject*, unsigned long, void*, void* call) { *static_cast<int*>(call) = 1; }
};

OffscreenWindow::OffscreenWindow(int width_px, int height_px) : impl_(std::make_unique<Impl>()), width_(width_px), height_(height_px) {
  if (width_px < 16 || height_px < 16 || width_px > 16384 || height_px > 16384)
    throw InputError("image size " + std::to_string(width_px) + " x " + std::to_string(height_px) + " px out of range [16, 16384]");
  check_gl_binding();
  Impl& m = *impl_;
  m.w = width_px;
  m.h = height_px;
  m.buffer.assign(std::size_t(width_px) * height_px * 4, 0);
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         24,
                         OSMESA_STENCIL_BITS,
                         8,
                         OSMESA_PROFILE,
                         OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         3,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         2,
                         0};
  m.ctx = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!m.ctx) throw RunError("off-screen rendering: OSMesa could not create an OpenGL 3.2 core context");
  if (!OSMesaMakeCurrent(m.ctx, m.buffer.data(), GL_UNSIGNED_BYTE, m.w, m.h))
    throw RunError("off-screen rendering: OSMesaMakeCurrent failed");
  m.make_current->SetCallback(&Impl::on_make_current);
  m.make_current->SetClientData(&m);
  m.is_current->SetCallback(&Impl::on_is_current);
  m.is_current->SetClientData(&m);
  m.supports->SetCallback(&Impl::answer_yes);
  m.is_direct->SetCallback(&Impl::answer_yes);
  m.win->AddObserver(vtkCommand::WindowMakeCurrentEvent, m.make_current);
  m.win->AddObserver(vtkCommand::WindowIsCurrentEvent, m.is_current);
  m.win->AddObserver(vtkCommand::WindowSupportsOpenGLEvent, m.supports);
  m.win->AddObserver(vtkCommand::WindowIsDirectEvent, m.is_direct);
  m.win->SetSize(width_px, height_px);
  m.win->SetMultiSamples(0);  // MSAA on llvmpipe costs several times the frame
  m.win->SetIsDirect(1);
  m.win->SetSupportsOpenGL(1);
  m.win->SetOwnContext(0);
  m.win->SetIsCurrent(true);
  m.win->SetReadyForRendering(true);
}

OffscreenWindow::~OffscreenWindow() {
  if (!impl_) return;
  // Let VTK free its GL objects while the context is still current.
  impl_->win->Finalize();
  if (impl_->ctx) OSMesaDestroyContext(impl_->ctx);
}

vtkGenericOpenGLRenderWindow* OffscreenWindow::window() const { return impl_->win; }

namespace {
std::atomic<const std::atomic<int>*> g_stop_flag{nullptr};
}  // namespace

void set_stop_flag(const std::atomic<int>* flag) { g_stop_flag.store(flag); }

void OffscreenWindow::write_png(const std::string& path) {
  if (const std::atomic<int>* stop = g_stop_flag.load(); stop && stop->load() != 0)
    throw Interrupted("interrupted before " + path + " was drawn (the pictures before it are complete)");
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  impl_->win->Render();
  glFinish();
  const auto t1 = clock::now();
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(impl_->win);
  grab->SetInputBufferTypeToRGB();
  grab->ShouldRerenderOff();
  grab->ReadFrontBufferOff();
  grab->Update();
  const auto t2 = clock::now();
  const std::string part = path + ".part";
  if (const std::string in_the_way = picture_in_the_way(path); !in_the_way.empty()) throw IoError("cannot write " + in_the_way);
  vtkNew<vtkPNGWriter> png;
  png->SetFileName(part.c_str());
  png->SetInputConnection(grab->GetOutputPort());
  png->SetCompressionLevel(png_compression);
  png->AddText(kPngSoftwareKey, kPngSoftware);
  png->Write();
  if (png->GetErrorCode() != 0 || !std::filesystem::exists(part)) {
    const int err = errno;
    std::remove(part.c_str());
    throw IoError("cannot write " + path + (err != 0 ? std::string(": ") + std::strerror(err) : std::string()));
  }
  std::filesystem::rename(part, path);
  const auto t3 = clock::now();
  last_render_s = std::chrono::duration<double>(t1 - t0).count();
  last_readback_s = std::chrono::duration<double>(t2 - t1).count();
  last_png_s = std::chrono::duration<double>(t3 - t2).count();
}

}  // namespace mixstress::render
