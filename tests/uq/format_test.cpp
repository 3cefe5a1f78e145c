#include "uq/format.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

using gsashape::uq::format_number;

TEST_CASE("format_number writes the shortest decimal that reads back exactly") {
  // Typed decimals come back as typed, not as their binary expansion.
  CHECK(format_number(0.2) == "0.2");
  CHECK(format_number(1.0) == "1");
  CHECK(format_number(-3.5606) == "-3.5606");
  CHECK(format_number(1e-300) == "1e-300");
  // Computed values keep every digit they need: the text parses to the same double.
  for (double x : {1.0 / 3.0, 0.1 + 0.2, std::nextafter(1.0, 2.0), 2.2250738585072014e-308,
                   -std::numeric_limits<double>::max()}) {
    CHECK(std::stod(format_number(x)) == x);
  }
  CHECK(format_number(0.1 + 0.2) == "0.30000000000000004");
}

TEST_CASE("format_number names values that are not finite") {
  CHECK(format_number(std::numeric_limits<double>::quiet_NaN()) == "nan");
  CHECK(format_number(std::numeric_limits<double>::infinity()) == "inf");
  CHECK(format_number(-std::numeric_limits<double>::infinity()) == "-inf");
}

TEST_CASE("split keeps empty parts, so a field count is the separator count plus one") {
  using gsashape::uq::split;
  using V = std::vector<std::string>;
  CHECK(split("uniform:0.2:1", ':') == V{"uniform", "0.2", "1"});
  CHECK(split("a::b", ':') == V{"a", "", "b"});
  CHECK(split(":", ':') == V{"", ""});
  CHECK(split("", ':') == V{""});
  CHECK(split("no separator", ':') == V{"no separator"});
}

TEST_CASE("parse_number reads finite decimals and names the field otherwise") {
  using gsashape::uq::parse_number;
  CHECK(parse_number("x", "0.85") == 0.85);
  CHECK(parse_number("x", "-1e-3") == -1e-3);
  // Each rejected text: trailing junk, empty, hexadecimal, not finite.
  for (const char* bad : {"0.85x", "", "0x10", "nan", "inf", "1e999", "abc"}) {
    try {
      parse_number("--shapley-limit limit", bad);
      FAIL("accepted \"" << bad << "\"");
    } catch (const std::invalid_argument& e) {
      CHECK(std::string(e.what()) ==
            "--shapley-limit limit = \"" + std::string(bad) + "\": expected a finite number");
    }
  }
}
