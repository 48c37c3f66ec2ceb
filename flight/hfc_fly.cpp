// hfc-fly: the flight module against software-in-the-loop helicopters; the
// vehicle process flies the SIL helicopter (sil_hardware.hpp).
#include "flight/fly_command.hpp"
#include "flight/sil_hardware.hpp"

int main(int argc, char** argv) { return hfc::flight::fly_main(argc, argv, hfc::flight::make_sil_hardware); }
