# design: the workflow and the command line (reads specs and models, runs
# synthesis and analysis, writes reports).
add_library(hfc_design_core json_io.cpp plant_model.cpp design_spec.cpp margin_report.cpp formation_design.cpp
  gain_set_export.cpp gain_set_reach_time.cpp gain_set_tools.cpp gain_set_signing.cpp html_report.cpp html_page.cpp campaign_spec.cpp campaign.cpp campaign_report.cpp
  multi_follower_design.cpp reconfiguration_design.cpp obstacle_certificate.cpp)
target_link_libraries(hfc_design_core PUBLIC hfc_analysis hfc_formation hfc_des hfc_flight hfc_plots nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE hfc_sodium NLopt::nlopt)
target_compile_definitions(hfc_design_core PRIVATE HFC_GIT_COMMIT="${HFC_GIT_COMMIT}")

# MAT-files for MATLAB/Octave through libmatio (Debian libmatio-dev).
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
add_library(hfc_mat_export mat_export.cpp)
target_link_libraries(hfc_mat_export PUBLIC hfc_design_core PRIVATE PkgConfig::MATIO)

add_executable(hfc-design main.cpp)
target_link_libraries(hfc-design PRIVATE hfc_design_core hfc_mat_export hfc_des hfc_plots CLI11::CLI11)
target_compile_definitions(hfc-design PRIVATE HFC_GIT_COMMIT="${HFC_GIT_COMMIT}")
# Default specs come from $HFC_DATA_DIR, ./data, or the installed data folder
# (main.cpp: data_dir), never from the source tree the binary was built in.
include(GNUInstallDirs)
target_compile_definitions(hfc-design PRIVATE HFC_INSTALLED_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/hfc")

# hfc-campaign: robustness campaigns (docs/campaign.md). Built with MPI where
# Debian's OpenMPI is installed (scripts/install-deps.sh installs it), so the
# same binary runs alone or under mpirun.
# MPI comes first on the link line: Ipopt's sequential MUMPS (libdmumps_seq)
# defines stub MPI_Init/MPI_Comm_size symbols, and whichever library the
# dynamic linker meets first wins (found with gdb: MPI_Init resolved to the stub).
add_executable(hfc-campaign campaign_main.cpp)
if(MPI_C_FOUND)
  target_link_libraries(hfc-campaign PRIVATE MPI::MPI_C)
  target_compile_definitions(hfc-campaign PRIVATE HFC_WITH_MPI)
endif()
target_link_libraries(hfc-campaign PRIVATE hfc_design_core CLI11::CLI11)
target_compile_definitions(hfc-campaign PRIVATE HFC_GIT_COMMIT="${HFC_GIT_COMMIT}")
