// The headers nearly every test includes, precompiled once per build and reused by every
// CppUTest executable (toolchain/locopush.cmake, locopush_add_test): parsing Eigen alone
// costs about a second per translation unit. Only system and library headers belong here;
// a test still includes what it uses, so it compiles the same without this file.
#pragma once

#include <CppUTest/TestHarness.h>
#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>
