#pragma once
// The upper layer of the fixture; it may include control/.
#include "control/Bad.hpp"
