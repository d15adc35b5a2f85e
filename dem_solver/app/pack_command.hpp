// dem_solver pack --width W --height H --r-min A --r-max B [--size-exponent S] [--hole X,Y,R]
//                 [--seed N] --out FILE.h5: a packing written for [dem] particles_file.
#pragma once
#include <string>
#include <vector>

namespace hf::dem {
int run_pack(const std::vector<std::string>& options);
}
