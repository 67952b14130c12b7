// Declared plugin parameters: parsing and validating configured text, defaults, typed access.
// Uses the specs the test plugin libtest_good.so declares for test::GoodSampler, so the specs a
// real plugin hands across the library boundary are what is checked.
#include <gtest/gtest.h>

#include <filesystem>
#include <mavplan/params.hpp>
#include <mavplan/plugin_loader.hpp>
#include <stdexcept>
#include <string>
#include <variant>

#include "test_helpers.hpp"

namespace {

using mavplan::ParamSpec;
using mavplan::ParamType;
using mavplan::ParamValue;

class GoodSamplerParams : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    library_ = mavplan::PluginLibrary::open(
        (std::filesystem::path(MAVPLAN_TEST_PLUGIN_DIR) / "libtest_good.so").string());
  }
  static void TearDownTestSuite() { library_.reset(); }

  const ParamSpec& spec(const std::string& name) const {
    for (const auto& cls : library_->manifest().classes)
      if (cls.type == "test::GoodSampler")
        for (const auto& s : cls.params)
          if (s.name == name) return s;
    throw std::logic_error("test::GoodSampler declares no parameter " + name);
  }
  const std::vector<ParamSpec>& specs() const { return library_->manifest().classes.at(0).params; }

  // The parsed value, failing the test on an error.
  ParamValue parse(const std::string& name, const std::string& text) const {
    auto result = mavplan::parseParamValue(spec(name), text);
    if (auto error = std::get_if<std::string>(&result)) {
      ADD_FAILURE() << name << " = '" << text << "' refused: " << *error;
      return ParamValue{false};
    }
    return std::get<ParamValue>(result);
  }
  // The error message, failing the test when the text is accepted.
  std::string error(const std::string& name, const std::string& text) const {
    auto result = mavplan::parseParamValue(spec(name), text);
    if (auto message = std::get_if<std::string>(&result)) {
      EXPECT_FALSE(message->empty());
      return *message;
    }
    ADD_FAILURE() << name << " = '" << text << "' accepted as "
                  << mavplan::toString(std::get<ParamValue>(result));
    return "";
  }

  static mavplan::PluginLibraryPtr library_;
};

mavplan::PluginLibraryPtr GoodSamplerParams::library_;

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST_F(GoodSamplerParams, DefaultsCoverEveryDeclaredParameter) {
  const mavplan::ParamValues values = mavplan::defaultParamValues(specs());
  EXPECT_EQ(values.all().size(), 4u);
  EXPECT_DOUBLE_EQ(values.getDouble("scale_m"), 1.5);
  EXPECT_TRUE(values.getBool("enabled"));
  EXPECT_EQ(values.getString("mode"), "uniform");
  EXPECT_EQ(values.getInt("tries"), 3);
  EXPECT_DOUBLE_EQ(values.getDouble("tries"), 3.0);  // getDouble accepts Int values
}

TEST_F(GoodSamplerParams, DoubleAcceptsNumbersInRange) {
  EXPECT_EQ(parse("scale_m", "2.5"), ParamValue{2.5});
  EXPECT_EQ(parse("scale_m", "0"), ParamValue{0.0});    // inclusive lower bound
  EXPECT_EQ(parse("scale_m", "10"), ParamValue{10.0});  // inclusive upper bound
  EXPECT_EQ(parse("scale_m", "1e-3"), ParamValue{1e-3});
  mavplan::ParamValues values;
  values.set("scale_m", parse("scale_m", "7"));  // written without a decimal point
  EXPECT_DOUBLE_EQ(values.getDouble("scale_m"), 7.0);
}

TEST_F(GoodSamplerParams, DoubleRefusesOtherText) {
  for (const std::string text : {"", "abc", "1.5m", "1,5", "two", " "}) {
    SCOPED_TRACE("'" + text + "'");
    const std::string message = error("scale_m", text);
    EXPECT_CONTAINS(message, "double");  // what would be accepted
    if (!text.empty() && text != " ") {
      EXPECT_CONTAINS(message, text);
    }
  }
}

TEST_F(GoodSamplerParams, DoubleRefusesNonFiniteValues) {
  for (const std::string text : {"nan", "NaN", "inf", "-inf", "1e999"}) {
    SCOPED_TRACE(text);
    error("scale_m", text);
  }
}

TEST_F(GoodSamplerParams, DoubleOutOfRangeNamesTheRange) {
  for (const std::string text : {"-0.001", "10.5", "-1", "100"}) {
    SCOPED_TRACE(text);
    const std::string message = error("scale_m", text);
    EXPECT_CONTAINS(message, "0");
    EXPECT_CONTAINS(message, "10");
  }
}

// The message shows the value as configured, not rounded: "10.000001" must not read "10".
TEST_F(GoodSamplerParams, OutOfRangeMessageShowsTheValueUnrounded) {
  EXPECT_CONTAINS(error("scale_m", "10.000001"), "10.000001");
  EXPECT_CONTAINS(error("scale_m", "-0.0000001"), "1e-07");
}

TEST_F(GoodSamplerParams, IntAcceptsIntegersInRange) {
  EXPECT_EQ(parse("tries", "1"), ParamValue{std::int64_t{1}});
  EXPECT_EQ(parse("tries", "100"), ParamValue{std::int64_t{100}});
  EXPECT_EQ(parse("tries", "42"), ParamValue{std::int64_t{42}});
}

TEST_F(GoodSamplerParams, IntRefusesFractionsTextAndOverflow) {
  for (const std::string text : {"", "2.5", "3.0", "three", "4x", "99999999999999999999999"}) {
    SCOPED_TRACE("'" + text + "'");
    const std::string message = error("tries", text);
    EXPECT_CONTAINS(message, "int");
  }
}

TEST_F(GoodSamplerParams, IntOutOfRange) {
  for (const std::string text : {"0", "101", "-5"}) {
    SCOPED_TRACE(text);
    const std::string message = error("tries", text);
    EXPECT_CONTAINS(message, "100");
  }
}

TEST_F(GoodSamplerParams, BoolAcceptsTrueAndFalse) {
  EXPECT_EQ(parse("enabled", "true"), ParamValue{true});
  EXPECT_EQ(parse("enabled", "false"), ParamValue{false});
}

TEST_F(GoodSamplerParams, BoolRefusesOtherText) {
  for (const std::string text : {"", "maybe", "2", "yes please", "truee"}) {
    SCOPED_TRACE("'" + text + "'");
    const std::string message = error("enabled", text);
    EXPECT_CONTAINS(message, "bool");
  }
}

TEST_F(GoodSamplerParams, StringChoices) {
  EXPECT_EQ(parse("mode", "uniform"), ParamValue{std::string("uniform")});
  EXPECT_EQ(parse("mode", "gaussian"), ParamValue{std::string("gaussian")});
  for (const std::string text : {"", "Uniform", "gauss", "uniform "}) {
    SCOPED_TRACE("'" + text + "'");
    const std::string message = error("mode", text);
    EXPECT_CONTAINS(message, "uniform");  // lists the choices
    EXPECT_CONTAINS(message, "gaussian");
  }
}

// ---------------------------------------------------------------------------------------------
// Specs defined here, for the cases the good plugin does not declare.

ParamSpec makeSpec(ParamType type, const std::string& default_value) {
  ParamSpec spec;
  spec.name = "p";
  spec.type = type;
  spec.default_value = default_value;
  return spec;
}

TEST(ParamSpec, StringWithoutChoicesAcceptsAnything) {
  const ParamSpec spec = makeSpec(ParamType::String, "");
  for (const std::string text : {"", "anything at all", "42"}) {
    auto result = mavplan::parseParamValue(spec, text);
    ASSERT_TRUE(std::holds_alternative<ParamValue>(result));
    EXPECT_EQ(std::get<ParamValue>(result), ParamValue{text});
  }
}

TEST(ParamSpec, OneSidedRanges) {
  ParamSpec spec = makeSpec(ParamType::Double, "1");
  spec.min = 0.5;
  EXPECT_TRUE(std::holds_alternative<ParamValue>(mavplan::parseParamValue(spec, "1e6")));
  EXPECT_TRUE(std::holds_alternative<std::string>(mavplan::parseParamValue(spec, "0.4")));
  spec.min.reset();
  spec.max = -1;
  EXPECT_TRUE(std::holds_alternative<ParamValue>(mavplan::parseParamValue(spec, "-1e6")));
  EXPECT_TRUE(std::holds_alternative<std::string>(mavplan::parseParamValue(spec, "0")));
}

TEST(ParamSpec, UnboundedNumbersAcceptNegatives) {
  EXPECT_EQ(std::get<ParamValue>(mavplan::parseParamValue(makeSpec(ParamType::Double, "0"), "-2.5")),
            ParamValue{-2.5});
  EXPECT_EQ(std::get<ParamValue>(mavplan::parseParamValue(makeSpec(ParamType::Int, "0"), "-7")),
            ParamValue{std::int64_t{-7}});
}

TEST(ParamSpec, InvalidDefaultIsAPluginBug) {
  ParamSpec out_of_range = makeSpec(ParamType::Double, "20");
  out_of_range.max = 10;
  ParamSpec bad_choice = makeSpec(ParamType::String, "c");
  bad_choice.choices = {"a", "b"};
  for (const ParamSpec& spec : {out_of_range, bad_choice, makeSpec(ParamType::Bool, "maybe"),
                                makeSpec(ParamType::Int, "1.5"), makeSpec(ParamType::Double, "")}) {
    SCOPED_TRACE(spec.default_value);
    try {
      mavplan::defaultParamValues({makeSpec(ParamType::Int, "1"), spec});
      ADD_FAILURE() << "invalid default accepted";
    } catch (const std::logic_error& e) {
      EXPECT_TRUE(contains(e.what(), "'p'") || contains(e.what(), " p ")) << e.what();  // names the parameter
    }
  }
}

TEST(ParamSpec, NoSpecsNoValues) { EXPECT_TRUE(mavplan::defaultParamValues({}).all().empty()); }

TEST(ParamValues, TypedAccess) {
  mavplan::ParamValues values;
  values.set("d", 1.25);
  values.set("i", std::int64_t{4});
  values.set("b", true);
  values.set("s", std::string("text"));
  EXPECT_TRUE(values.has("d"));
  EXPECT_FALSE(values.has("missing"));
  EXPECT_DOUBLE_EQ(values.getDouble("d"), 1.25);
  EXPECT_DOUBLE_EQ(values.getDouble("i"), 4.0);
  EXPECT_EQ(values.getInt("i"), 4);
  EXPECT_TRUE(values.getBool("b"));
  EXPECT_EQ(values.getString("s"), "text");
  values.set("d", 2.5);  // set replaces
  EXPECT_DOUBLE_EQ(values.getDouble("d"), 2.5);
  EXPECT_EQ(values.all().size(), 4u);
}

TEST(ParamValues, WrongTypeOrUndeclaredNameThrows) {
  mavplan::ParamValues values;
  values.set("d", 1.25);
  values.set("s", std::string("text"));
  values.set("b", false);
  EXPECT_ANY_THROW(values.getInt("d"));  // no silent truncation
  EXPECT_ANY_THROW(values.getBool("d"));
  EXPECT_ANY_THROW(values.getString("d"));
  EXPECT_ANY_THROW(values.getDouble("s"));
  EXPECT_ANY_THROW(values.getDouble("b"));
  EXPECT_ANY_THROW(values.getDouble("missing"));
  EXPECT_ANY_THROW(values.getString("missing"));
}

TEST(ParamValue, ToString) {
  EXPECT_EQ(mavplan::toString(ParamValue{true}), "true");
  EXPECT_EQ(mavplan::toString(ParamValue{false}), "false");
  EXPECT_EQ(mavplan::toString(ParamValue{std::int64_t{-12}}), "-12");
  EXPECT_EQ(mavplan::toString(ParamValue{2.5}), "2.5");
  EXPECT_EQ(mavplan::toString(ParamValue{std::string("abc")}), "abc");
}

// What toString(double) prints parses back to the same value wherever it is shown to users.
TEST(ParamValue, DoubleTextRoundTrips) {
  const ParamSpec spec = makeSpec(ParamType::Double, "0");
  for (double v : {0.1, 1.0 / 3.0, 123456.789, 1e-7, -2.5}) {
    SCOPED_TRACE(v);
    const std::string text = mavplan::toString(ParamValue{v});
    EXPECT_EQ(std::get<ParamValue>(mavplan::parseParamValue(spec, text)), ParamValue{v}) << text;
  }
}

TEST(ParamType, ToString) {
  EXPECT_STREQ(mavplan::toString(ParamType::Double), "double");
  EXPECT_STREQ(mavplan::toString(ParamType::Int), "int");
  EXPECT_STREQ(mavplan::toString(ParamType::Bool), "bool");
  EXPECT_STREQ(mavplan::toString(ParamType::String), "string");
}

}  // namespace
