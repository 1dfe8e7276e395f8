// Copyright poseinit authors.
#include <gtest/gtest.h>
