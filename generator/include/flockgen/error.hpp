// error.hpp - the one exception type of the generator.
//
// Every failure the user can cause (bad config, unreadable or ill-shaped roll
// data, not enough memory, an HDF5 write error) is thrown as flockgen::Error
// with a single line of text that names the problem; flockgen's main prints
// that line and exits with a non-zero code.
#pragma once

#include <stdexcept>
#include <string>

namespace flockgen {

class Error : public std::runtime_error {
public:
    explicit Error(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace flockgen
