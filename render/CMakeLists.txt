# render/: off-screen pictures and plots (VTK 9.1 on an OSMesa context, no X
# server). Nothing in kernels/ or host/ depends on it.
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel CommonTransforms FiltersSources FiltersCore FiltersGeneral RenderingCore RenderingOpenGL2
             RenderingFreeType RenderingAnnotation RenderingContext2D RenderingContextOpenGL2 ChartsCore ViewsContext2D IOImage InteractionStyle)
find_library(MIXSTRESS_OSMESA_LIBRARY OSMesa REQUIRED)
find_path(MIXSTRESS_OSMESA_INCLUDE GL/osmesa.h REQUIRED)

add_library(mixstress_render STATIC offscreen_window.cpp scene_parts.cpp style.cpp occlusion.cpp mixer_view.cpp cell_map.cpp plots.cpp run_data.cpp pictures.cpp run_plots.cpp rod_pictures.cpp run_report.cpp rod_report.cpp study_plots.cpp static_plot.cpp)
target_include_directories(mixstress_render PUBLIC ${CMAKE_SOURCE_DIR} PRIVATE ${MIXSTRESS_OSMESA_INCLUDE})
# libOSMesa first: VTK calls glClear, glViewport, glReadPixels... directly,
# and they must bind to OSMesa, not to glvnd's libOpenGL that the VTK
# libraries pull in (wrong order = black images; check_gl_binding() guards).
target_link_libraries(mixstress_render PUBLIC ${MIXSTRESS_OSMESA_LIBRARY} mixstress_host ${CMAKE_DL_LIBS} ${VTK_LIBRARIES}
                      PRIVATE mixstress_warnings)
# The executable exports the GLX shims of offscreen_window.cpp to GLEW.
target_link_options(mixstress_render INTERFACE "LINKER:--dynamic-list=${CMAKE_CURRENT_SOURCE_DIR}/glx_exports.list")
vtk_module_autoinit(TARGETS mixstress_render MODULES ${VTK_LIBRARIES})
