#include <gtest/gtest.h>

#include "engine/param_table.h"
#include "engine/params.h"

using namespace hopper;

TEST(Params, DefaultsAreValid) { EXPECT_NO_THROW(validate(Params{})); }

TEST(Params, OutOfRangeNamesKeyValueUnitAndRange) {
  Params p;
  p.hopper.theta_deg = 200;
  try {
    validate(p);
    FAIL() << "theta 200 accepted";
  } catch (const ParamError& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("hopper.theta_deg"), std::string::npos) << m;
    EXPECT_NE(m.find("200"), std::string::npos) << m;
    EXPECT_NE(m.find("[10, 180] deg"), std::string::npos) << m;
  }
}

TEST(Params, SuffixLookupAndClosestKey) {
  ASSERT_NE(find_field("outlet_d0"), nullptr);
  EXPECT_STREQ(find_field("outlet_d0")->key, "hopper.outlet_d0");
  EXPECT_EQ(find_field("no_such_key"), nullptr);
  EXPECT_EQ(closest_key("contact.muu"), "contact.mu");
}

TEST(Params, OutletWiderThanContainerIsRefused) {
  Params p;
  p.hopper.width_d0 = 10;
  p.hopper.outlet_d0 = 9;
  EXPECT_THROW(validate(p), ParamError);
}

TEST(Params, NarrowContainerForManyGrainsIsSizedAtOnce) {
  // the sizing of a tall container takes the rectangle above the wedge in
  // one go: a narrow container for the most grains allowed is sized (or
  // refused) at once, not in hundreds of millions of steps
  Params p;
  p.particles.count = 5000000;
  p.hopper.width_d0 = 0.5;   // narrower than the outlet: refused
  EXPECT_THROW(validate(p), ParamError);
  p.hopper.width_d0 = 12;
  p.hopper.outlet_d0 = 4;
  const double d0 = p.d0_cm();
  const double W = container_width_cm(p) / d0, H = container_height_cm(p) / d0;
  EXPECT_DOUBLE_EQ(W, 12.0);
  // the loose fill's area fits below the top: H·W at least the fill's area
  const double fill = p.particles.fill_factor * 5000000 * 3.14159265358979 / 4.0 / 0.82;
  EXPECT_GT(H * W, fill);
  EXPECT_LT(H * W, 1.2 * fill);
}
