#pragma once
// The guard table format lives in control/ (the daemon's loader reads it and never links
// tools/reach); the solver's writer and tests use its names from here.
#include "control/GuardTableFormat.hpp"

namespace qrecover::reach {

using control::fnv1a64;
using control::guardHeaderChecksum;
using control::GuardSetKind;
using control::GuardSignConvention;
using control::GuardTableHeader;
using control::GuardTableParameter;
using control::GuardValueType;
using control::kFnv1a64Basis;
using control::kGuardControlMaximizes;
using control::kGuardDisturbanceMaximizes;
using control::kGuardTableMagic;
using control::kGuardTableMaxDims;
using control::kGuardTableMaxParameters;
using control::kGuardTableNameBytes;
using control::kGuardTableVersion;

}  // namespace qrecover::reach
