#pragma once
// One look for every picture: colour map, title, scalar bar (font sizes
// scale with the image height).
class vtkLookupTable;
class vtkTextActor;
class vtkScalarBarActor;
#include <string>

namespace mixstress::render {

void style_lut(vtkLookupTable* lut);  // blue (low) -> red (high), NaN grey
void style_title(vtkTextActor* t, int height_px);
// A printf format for scalar-bar labels over [lo, hi] ("%.0f" for 130, not "130.").
std::string auto_label_format(double lo, double hi);
void style_scalar_bar(vtkScalarBarActor* bar, vtkLookupTable* lut, const std::string& title, const std::string& label_format,
                      int height_px);

}  // namespace mixstress::render
