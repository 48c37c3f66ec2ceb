# plots: figures (issue 7, vector output issue 17): the plotting component and the design and flight figures.
# cairo draws (image, SVG and PDF surfaces, DejaVu through FreeType); OpenCV encodes PNG and video.
# OpenCV: only the four modules used. Debian ships OpenCVConfig.cmake only in
# libopencv-dev, which pulls every module (VTK, GDAL, ... with them); with just
# the module packages (scripts/install-deps.sh) they are found by hand.
# HFC_OPENCV_BY_HAND=ON takes that path even where the config exists (tested by .ci/run).
option(HFC_OPENCV_BY_HAND "find OpenCV's modules without OpenCVConfig.cmake" OFF)
if(NOT HFC_OPENCV_BY_HAND)
  find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs videoio)
endif()
if(NOT OpenCV_FOUND)
  find_path(HFC_OPENCV_INCLUDE opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
  set(OpenCV_INCLUDE_DIRS ${HFC_OPENCV_INCLUDE})
  set(OpenCV_LIBS)
  foreach(module core imgproc imgcodecs videoio)
    find_library(HFC_OPENCV_${module} opencv_${module} REQUIRED)
    list(APPEND OpenCV_LIBS ${HFC_OPENCV_${module}})
  endforeach()
  message(STATUS "OpenCV modules found by hand: ${OpenCV_LIBS}")
endif()
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo cairo-ft cairo-svg cairo-pdf freetype2)
add_library(hfc_plots figure.cpp design_figures.cpp flight_figures.cpp formation_figures.cpp automaton_figures.cpp)
target_include_directories(hfc_plots PUBLIC ${PROJECT_SOURCE_DIR} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(hfc_plots PUBLIC ${OpenCV_LIBS} hfc_analysis hfc_flight PRIVATE PkgConfig::CAIRO)
