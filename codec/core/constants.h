// Mathematical constants shared by the codec (C++17 has no std::numbers).
#pragma once

namespace patchwave {

inline constexpr double kPi = 3.14159265358979323846;

}  // namespace patchwave
