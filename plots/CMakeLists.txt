# plots: figures (issue 7, vector output issue 17): the plotting component and the design and flight figures.
# cairo draws (image, SVG and PDF surfaces, DejaVu through FreeType); OpenCV encodes PNG and video.
# OpenCV: only the four modules used, found by hand. Debian ships
# OpenCVConfig.cmake only in libopencv-dev, which pulls every module (VTK, GDAL,
# ... with them); scripts/install-deps.sh installs just the module packages.
# One way to find them everywhere, so the way CI builds is the way users build.
find_path(HFC_OPENCV_INCLUDE opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
set(OpenCV_INCLUDE_DIRS ${HFC_OPENCV_INCLUDE})
set(OpenCV_LIBS)
foreach(module core imgproc imgcodecs videoio)
  find_library(HFC_OPENCV_${module} opencv_${module} REQUIRED)
  list(APPEND OpenCV_LIBS ${HFC_OPENCV_${module}})
endforeach()
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo cairo-ft cairo-svg cairo-pdf freetype2)
add_library(hfc_plots figure.cpp design_figures.cpp flight_figures.cpp formation_figures.cpp automaton_figures.cpp)
target_include_directories(hfc_plots PUBLIC ${PROJECT_SOURCE_DIR})
# SYSTEM: OpenCV's own headers warn under -Wextra (deprecated enum arithmetic, ~450 lines a build), not our code.
target_include_directories(hfc_plots SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(hfc_plots PUBLIC ${OpenCV_LIBS} hfc_analysis hfc_flight PRIVATE PkgConfig::CAIRO)
