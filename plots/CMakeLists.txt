# plots: figures over OpenCV (issue 7): the plotting component and the design figures.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
add_library(hfc_plots figure.cpp design_figures.cpp flight_figures.cpp formation_figures.cpp automaton_figures.cpp)
target_include_directories(hfc_plots PUBLIC ${PROJECT_SOURCE_DIR} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(hfc_plots PUBLIC ${OpenCV_LIBS} hfc_analysis hfc_flight)
