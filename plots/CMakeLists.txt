# plots: figures (issue 7, vector output issue 17): the plotting component and the design and flight figures.
# cairo draws (image, SVG and PDF surfaces, DejaVu through FreeType); OpenCV encodes PNG and video.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo cairo-ft cairo-svg cairo-pdf freetype2)
add_library(hfc_plots figure.cpp design_figures.cpp flight_figures.cpp formation_figures.cpp automaton_figures.cpp)
target_include_directories(hfc_plots PUBLIC ${PROJECT_SOURCE_DIR} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(hfc_plots PUBLIC ${OpenCV_LIBS} hfc_analysis hfc_flight PRIVATE PkgConfig::CAIRO)
