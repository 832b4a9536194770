#include "style.hpp"

#include <vtkCoordinate.h>
#include <algorithm>
#include <cmath>
#include <vtkLookupTable.h>
#include <vtkScalarBarActor.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>

namespace mixstress::render {

void style_lut(vtkLookupTable* lut) {
  lut->SetNumberOfTableValues(256);
  lut->SetHueRange(0.667, 0.0);
  lut->SetSaturationRange(1, 1);
  lut->SetValueRange(1, 1);
  lut->SetNanColor(0.75, 0.75, 0.75, 1);
  lut->SetTableRange(0, 1);
  lut->Build();
}

void style_title(vtkTextActor* t, int height_px) {
  vtkTextProperty* p = t->GetTextProperty();
  p->SetFontSize(std::max(10, height_px / 42));
  p->SetColor(0, 0, 0);
  p->SetJustificationToLeft();
  p->SetVerticalJustificationToTop();
  t->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  t->GetPositionCoordinate()->SetValue(0.015, 0.985);
}

std::string auto_label_format(double lo, double hi) {
  const double a = std::max(std::abs(lo), std::abs(hi));
  if (a >= 1e5 || (a < 1e-2 && a > 0)) return "%.2e";
  if (hi - lo >= 20) return "%.0f";
  if (hi - lo >= 2) return "%.1f";
  return "%.3g";
}

void style_scalar_bar(vtkScalarBarActor* bar, vtkLookupTable* lut, const std::string& title, const std::string& label_format,
                      int height_px) {
  bar->SetLookupTable(lut);
  bar->SetTitle(title.c_str());
  bar->SetLabelFormat(label_format.c_str());
  bar->SetNumberOfLabels(6);
  bar->UnconstrainedFontSizeOn();
  bar->SetBarRatio(0.3);
  bar->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  bar->GetPositionCoordinate()->SetValue(0.84, 0.12);
  bar->SetWidth(0.15);
  bar->SetHeight(0.72);
  for (vtkTextProperty* p : {bar->GetTitleTextProperty(), bar->GetLabelTextProperty()}) {
    p->SetColor(0, 0, 0);
    p->SetFontSize(std::max(9, height_px / 50));
    p->BoldOff();
    p->ItalicOff();
    p->ShadowOff();
  }
}

}  // namespace mixstress::render
