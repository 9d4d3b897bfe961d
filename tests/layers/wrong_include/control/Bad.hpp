#pragma once
// The pure core reaching up into the loop core: what tools/check-layers must refuse.
#include "daemon/core/Core.hpp"
