#pragma once
// qrecover-top's frame: a snapshot as lines of plain text, each at most `width` columns (no
// escapes, no colour: it reads the same over ssh, in tmux and in a log). Pure: the terminal and
// DDS are elsewhere (tools/top/Terminal, tools/top/TopSubscriber).
#include <array>
#include <string>
#include <vector>

#include "tools/top/DashboardSnapshot.hpp"

namespace qrecover::top {

/// The narrowest frame drawn; a narrower terminal gets lines cut at its width.
inline constexpr int kMinWidth = 60;

std::vector<std::string> renderDashboard(const DashboardSnapshot& snapshot, int width);

/// `width` cells: '#' for the share `fraction` (clamped to [0, 1]) of it, '.' for the rest.
std::string bar(double fraction, int width);

/// Roll, pitch, yaw (ZYX Euler angles) and tilt (body z from world down) [deg] of a
/// world-from-body quaternion (w, x, y, z).
struct AttitudeDeg {
  double roll = 0.0;
  double pitch = 0.0;
  double yaw = 0.0;
  double tilt = 0.0;
};
AttitudeDeg attitudeDeg(const std::array<float, 4>& wxyz);

}  // namespace qrecover::top
