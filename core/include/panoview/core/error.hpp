#pragma once
// One error style for all of panoview: an exception whose message is prefixed by
// where it arose ("camera_yaml: left.yaml: missing camera_matrix"), so a user can
// act on it without a debugger.
#include <stdexcept>
#include <string>

namespace panoview {

class Error : public std::runtime_error {
public:
    Error(const std::string& where, const std::string& what)
        : std::runtime_error(where + ": " + what) {}
};

}  // namespace panoview
