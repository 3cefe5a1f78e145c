#pragma once
// Helpers of the dynamics tests: those shared by every test (invalid_argument_message).
#include "test_support.hpp"
