// The robot module's settings from torcs-bin's environment: the defaults, and a clear error
// naming the variable for anything that is not a number in its range (atoi bound port 0 for
// "abc" and wrapped ports above 65535; a huge timeout overflowed poll's int milliseconds).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>

#include "angles.h"
#include "scr_server.h"

using bamddpg::torcs_robot::ScrServerConfig;

namespace {

class Environment : public ::testing::Test {
 protected:
  void TearDown() override {
    for (const char* name : {"BAMDDPG_SCR_PORT", "BAMDDPG_SCR_TIMEOUT_MS", "BAMDDPG_SCR_SYNC",
                             "BAMDDPG_SCR_SYNC_LIMIT_S", "BAMDDPG_SCR_IDENTIFY_S"}) {
      ::unsetenv(name);
    }
  }
  void expectRefused(const char* name, const char* value, int car = 0) {
    ::setenv(name, value, 1);
    try {
      ScrServerConfig::fromEnvironment(car);
      ADD_FAILURE() << name << "=" << value << " was accepted";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
    ::unsetenv(name);
  }
};

}  // namespace

TEST_F(Environment, DefaultsAndValidSettings) {
  ScrServerConfig c = ScrServerConfig::fromEnvironment(2);
  EXPECT_EQ(c.port, 3003);
  EXPECT_EQ(c.timeout_s, 0.010);
  EXPECT_FALSE(c.sync);
  ::setenv("BAMDDPG_SCR_PORT", "3501", 1);
  ::setenv("BAMDDPG_SCR_SYNC", "1", 1);
  ::setenv("BAMDDPG_SCR_TIMEOUT_MS", "2.5", 1);
  c = ScrServerConfig::fromEnvironment(0);
  EXPECT_EQ(c.port, 3501);
  EXPECT_TRUE(c.sync);
  EXPECT_EQ(c.timeout_s, 0.0025);
}

TEST_F(Environment, ValuesOutsideTheirRangeAreErrorsNamingTheVariable) {
  expectRefused("BAMDDPG_SCR_PORT", "abc");
  expectRefused("BAMDDPG_SCR_PORT", "70000");
  expectRefused("BAMDDPG_SCR_PORT", "65535", 1);  // car 1 would be on 65536
  expectRefused("BAMDDPG_SCR_PORT", "3001x");
  expectRefused("BAMDDPG_SCR_PORT", "-5");
  expectRefused("BAMDDPG_SCR_TIMEOUT_MS", "1e12");
  expectRefused("BAMDDPG_SCR_SYNC", "yes");
  expectRefused("BAMDDPG_SCR_SYNC_LIMIT_S", "nan");
  expectRefused("BAMDDPG_SCR_IDENTIFY_S", "-1");
  // A zero wait breaks every race: no client could ever identify or answer in time.
  expectRefused("BAMDDPG_SCR_TIMEOUT_MS", "0");
  expectRefused("BAMDDPG_SCR_IDENTIFY_S", "0");
  expectRefused("BAMDDPG_SCR_SYNC_LIMIT_S", "0");
}

TEST(NormalisedAngle, IsTotalOverEveryDouble) {
  using bamddpg::torcs_robot::normalisedAngle;
  EXPECT_EQ(normalisedAngle(0.5), 0.5);
  EXPECT_EQ(normalisedAngle(M_PI + 0.5), M_PI + 0.5 - 2.0 * M_PI);
  EXPECT_EQ(normalisedAngle(-M_PI - 0.5), -M_PI - 0.5 + 2.0 * M_PI);
  EXPECT_NEAR(normalisedAngle(7.0 * M_PI + 0.25), -M_PI + 0.25, 1e-12);
  for (double a : {-1e300, 1e300, 123456789.0, -4e9, std::numeric_limits<double>::max()}) {
    const double n = normalisedAngle(a);
    EXPECT_GE(n, -M_PI) << a;
    EXPECT_LE(n, M_PI) << a;
  }
  EXPECT_TRUE(std::isnan(normalisedAngle(std::numeric_limits<double>::infinity())));
  EXPECT_TRUE(std::isnan(normalisedAngle(-std::numeric_limits<double>::infinity())));
  EXPECT_TRUE(std::isnan(normalisedAngle(std::nan(""))));
}
