#pragma once
// An off-screen VTK render window on an OSMesa context (no X server, DISPLAY
// may be unset). See ../shared/spec/offscreen-rendering.md for why it is done
// this way: Debian's VTK is built for X only, so the window is a
// vtkGenericOpenGLRenderWindow driven by our own OSMesa context, and GLEW is
// given the few GLX functions it looks up (exported by the executable).
#include <atomic>
#include <memory>
#include <string>

class vtkGenericOpenGLRenderWindow;

namespace mixstress::render {

// Throws RunError unless the GL functions VTK calls directly (glClear...)
// resolve to libOSMesa; a wrong link order gives silently black images.
// Returns the library glClear comes from.
std::string check_gl_binding();

// A flag a signal handler sets (nullptr: none): every picture is written
// whole, and once the flag is set the next one throws Interrupted instead
// (before it is drawn), so Ctrl-C stops a set of pictures between two
// files and leaves no .part.
void set_stop_flag(const std::atomic<int>* flag);

class OffscreenWindow {
 public:
  OffscreenWindow(int width_px, int height_px);
  ~OffscreenWindow();
  OffscreenWindow(const OffscreenWindow&) = delete;
  OffscreenWindow& operator=(const OffscreenWindow&) = delete;
  vtkGenericOpenGLRenderWindow* window() const;
  int width() const { return width_; }
  int height() const { return height_; }
  // Renders and writes the window as PNG to path (via path.part, renamed);
  // throws Interrupted instead once the stop flag is set.
  void write_png(const std::string& path);
  // Seconds of the last write_png: drawing (Render + glFinish), read-back,
  // PNG encoding and file write.
  double last_render_s = 0, last_readback_s = 0, last_png_s = 0;
  int png_compression = 4;  // zlib level: 9 costs twice the time for a few % of size

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int width_, height_;
};

}  // namespace mixstress::render
