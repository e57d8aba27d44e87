// The JSON problem format: every field error names the field (and contact), and valid input
// becomes exactly the contacts it describes.
#include "problem_json.hpp"

#include <gtest/gtest.h>

namespace {

using handrig::gfo_json::ProblemError;
using handrig::gfo_json::parse_problem_text;

std::string error_of(const std::string& text) {
  try {
    (void)parse_problem_text(text);
  } catch (const ProblemError& e) {
    return e.what();
  }
  return "";
}

TEST(ProblemJson, ValidInput_BecomesTheDescribedContacts) {
  const auto p = parse_problem_text(R"({"contacts": [
      {"position": [0.11, 0, 0], "normal": [-1, 0, 0], "model": "pcwf", "mu": 0.5},
      {"position": [0, 0.05, 0], "normal": [0, -2, 0], "model": "soft", "mu": 0.4, "mu_t": 0.02,
       "tangent": [0, 0, 1], "cost_weight": 2.0, "max_normal_force": 8}],
     "wrench": [0, 0, 5.88, 0, 0, 0]})");
  ASSERT_EQ(p.contacts.size(), 2u);
  EXPECT_EQ(p.contacts[1].model, handrig::gfo::ContactModel::soft_finger);
  EXPECT_DOUBLE_EQ(p.contacts[1].mu_torsion_m, 0.02);
  EXPECT_TRUE(p.contacts[1].has_tangent);
  EXPECT_DOUBLE_EQ(p.contacts[1].cost_weight, 2.0);
  EXPECT_DOUBLE_EQ(p.wrench(2), 5.88);
  ASSERT_EQ(p.limits.size(), 1u);
  EXPECT_EQ(p.limits[0].contact, 1);
  EXPECT_DOUBLE_EQ(p.limits[0].bound, 8.0);
}

TEST(ProblemJson, EachBadField_IsNamed) {
  const std::string c = R"({"position": [0.1, 0, 0], "normal": [-1, 0, 0], "model": "pcwf", "mu": 0.5})";
  EXPECT_EQ(error_of(R"({"wrench": [0,0,0,0,0,0]})"), "contacts: is missing");
  EXPECT_EQ(error_of("{\"contacts\": [" + c + "]}"), "wrench: is missing");
  EXPECT_EQ(error_of(R"({"contacts": [{"position": [0.1,0,0], "normal": [0,0,0], "model": "pcwf", "mu": 0.5}], "wrench": [0,0,0,0,0,0]})"),
            "contacts[0].normal: must not be zero");
  EXPECT_EQ(error_of("{\"contacts\": [" + c + R"(, {"position": [0,0,0], "normal": [1,0,0], "model": "soft", "mu": 0.5}], "wrench": [0,0,0,0,0,0]})"),
            "contacts[1].mu_t: is missing (a soft contact needs its torsional coefficient [m])");
  EXPECT_EQ(error_of(R"({"contacts": [{"position": [0.1,0,0], "normal": [-1,0,0], "model": "pcwf", "mu": -1}], "wrench": [0,0,0,0,0,0]})"),
            "contacts[0].mu: must be > 0");
  EXPECT_EQ(error_of(R"({"contacts": [{"position": [0.1,"x",0], "normal": [-1,0,0], "model": "pcwf", "mu": 1}], "wrench": [0,0,0,0,0,0]})"),
            "contacts[0].position[1]: must be a number");
  EXPECT_NE(error_of("{\"contacts\": [" + c + "], \"wrench\": [0,0,1e999,0,0,0]}").find("number overflow"), std::string::npos);
  EXPECT_EQ(error_of("{\"contacts\": []}"), "contacts: must be a non-empty array");
  EXPECT_EQ(error_of(R"({"contacts": [{"position": [0.1,0,0], "normal": [-1,0,0], "model": "pcwf", "mu": 0.5, "tangent": [-2,0,0]}], "wrench": [0,0,0,0,0,0]})"),
            "contacts[0]: tangent is parallel to the normal");
  EXPECT_NE(error_of("{\"contacts\": [" + c + "], \"wrench\": [NaN,0,0,0,0,0]}").find("malformed JSON"), std::string::npos);
}

// A normal-force limit must be a finite number > 0 (every force inside a cone has a normal
// force > 0): 0, -0, negative, non-numbers and overflow are refused naming the contact's field.
TEST(ProblemJson, NormalForceLimitNotPositive_IsNamed) {
  const auto with_limit = [](const std::string& limit) {
    return R"({"contacts": [{"position": [0.1,0,0], "normal": [-1,0,0], "model": "pcwf", "mu": 0.5},
                            {"position": [-0.1,0,0], "normal": [1,0,0], "model": "pcwf", "mu": 0.5,
                             "max_normal_force": )" + limit + R"(}], "wrench": [0,0,0,0,0,0]})";
  };
  for (const char* limit : {"0", "-0.0", "-1", "-1e-300"}) {
    EXPECT_EQ(error_of(with_limit(limit)), "contacts[1].max_normal_force: must be > 0") << limit;
  }
  EXPECT_EQ(error_of(with_limit("\"4\"")), "contacts[1].max_normal_force: must be a number");
  EXPECT_EQ(error_of(with_limit("null")), "contacts[1].max_normal_force: must be a number");
  EXPECT_NE(error_of(with_limit("1e999")).find("number overflow"), std::string::npos);
  EXPECT_NE(error_of(with_limit("NaN")).find("malformed JSON"), std::string::npos);
  EXPECT_EQ(error_of(with_limit("1e-3")), "");
}

}  // namespace
