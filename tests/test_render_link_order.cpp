// The start-up guard: this binary is linked on purpose with glvnd's
// libOpenGL and the VTK libraries before libOSMesa, the order that gives
// black images. check_gl_binding() must refuse it with a clear message
// instead of letting VTK draw.
#include <gtest/gtest.h>

#include <cstdio>

#include "host/errors.hpp"
#include "render/offscreen_window.hpp"

using namespace mixstress;

TEST(RenderLinkOrder, WrongOrderIsRefusedWithAClearMessage) {
  try {
    const std::string lib = render::check_gl_binding();
    FAIL() << "glClear resolved to " << lib << " although libOSMesa was linked last";
  } catch (const RunError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("glClear resolves to"), std::string::npos) << m;
    EXPECT_NE(m.find("Link libOSMesa before the VTK libraries"), std::string::npos) << m;
    EXPECT_EQ(m.find("OSMesa.so"), std::string::npos) << m;
    std::printf("guard: %s\n", m.c_str());
  }
  EXPECT_THROW(render::OffscreenWindow(64, 64), RunError);
}
