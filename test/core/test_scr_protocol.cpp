#include <gtest/gtest.h>

#include <unistd.h>

#include <clocale>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>

#include "bamddpg/envs/torcs/scr_protocol.h"

using namespace bamddpg;

namespace {

ScrSensors sampleSensors() {
  ScrSensors s;
  s.angle = 0.125;
  s.cur_lap_time = 12.5;
  s.damage = 3;
  s.dist_from_start = 1234.5;
  s.dist_raced = 2234.25;
  s.fuel = 93.75;
  s.gear = 3;
  s.last_lap_time = 0;
  for (int i = 0; i < kScrOpponentSectors; ++i) s.opponents[static_cast<size_t>(i)] = 200 - i;
  s.race_pos = 1;
  s.rpm = 6543.5;
  s.speed_x = 101.25;
  s.speed_y = -1.5;
  s.speed_z = 0.25;
  for (int i = 0; i < kScrTrackSensors; ++i) s.track[static_cast<size_t>(i)] = 5.5 + i;
  s.track_pos = -0.375;
  s.wheel_spin_vel = {80.5, 81.5, 82.5, 83.5};
  s.z = 0.34375;
  s.focus = {-1, -1, -1, -1, -1};
  return s;
}

ScrServerMessage parse(const std::string& text, ScrSensors& s) {
  return parseScrServerMessage(text.data(), text.size(), s);
}

void expectRejected(const std::string& packet, const std::string& reason) {
  ScrSensors s = sampleSensors();
  try {
    parse(packet, s);
    ADD_FAILURE() << "accepted: " << packet.substr(0, 80);
  } catch (const ScrParseError& e) {
    EXPECT_NE(std::string(e.what()).find(reason), std::string::npos) << e.what();
  }
  EXPECT_EQ(s.speed_x, 101.25) << "a refused packet must not change the sensors";
}

}  // namespace

TEST(ScrProtocol, SensorsRoundTripWithEveryField) {
  const ScrSensors in = sampleSensors();
  ScrSensors out;
  ASSERT_EQ(parse(formatScrSensors(in), out), ScrServerMessage::kSensors);
  EXPECT_EQ(out.angle, in.angle);
  EXPECT_EQ(out.cur_lap_time, in.cur_lap_time);
  EXPECT_EQ(out.dist_raced, in.dist_raced);
  EXPECT_EQ(out.gear, 3);
  EXPECT_EQ(out.opponents, in.opponents);
  EXPECT_EQ(out.track, in.track);
  EXPECT_EQ(out.wheel_spin_vel, in.wheel_spin_vel);
  EXPECT_EQ(out.focus, in.focus);
  EXPECT_EQ(out.track_pos, in.track_pos);
  EXPECT_EQ(out.z, in.z);
  // Speeds cross the wire in km/h ("%.9g" of 101.25 * 3.6) and come back in m/s.
  EXPECT_NE(formatScrSensors(in).find("(speedX 364.5)"), std::string::npos) << formatScrSensors(in);
  EXPECT_DOUBLE_EQ(out.speed_x, in.speed_x);
  EXPECT_DOUBLE_EQ(out.speed_y, in.speed_y);
  EXPECT_DOUBLE_EQ(out.speed_z, in.speed_z);
  EXPECT_FALSE(out.has_pose);
  EXPECT_FALSE(out.has_sim_time);
  // The extensions travel when present.
  ScrSensors extended = in;
  extended.has_pose = true;
  extended.yaw = -0.75;
  extended.has_sim_time = true;
  extended.sim_time = 12.346;
  ASSERT_EQ(parse(formatScrSensors(extended), out), ScrServerMessage::kSensors);
  EXPECT_TRUE(out.has_pose);
  EXPECT_EQ(out.yaw, -0.75);
  EXPECT_TRUE(out.has_sim_time);
  EXPECT_DOUBLE_EQ(out.sim_time, 12.346);
}

TEST(ScrProtocol, ParsesByKeyInAnyOrderAndSkipsUnknownKeys) {
  const std::string reordered =
      "(z 0.3)(focus -1 -1 -1 -1 -1)(wheelSpinVel 1 2 3 4)(trackPos 0.1)"
      "(track 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19)(speedZ 0)(speedY 0)(speedX 55)(rpm 4000)"
      "(racePos 2)(opponents 200 200 200 200 200 200 200 200 200 200 200 200 200 200 200 200 200 200 200 200 200 200 "
      "200 200 200 200 200 200 200 200 200 200 200 200 200 200)(lastLapTime 0)(gear 2)(fuel 50)(distRaced 10)"
      "(distFromStart 5)(damage 0)(curLapTime 1.5)(angle -0.2)(someNewSensor 7 8)(x 10)(y -20)(yaw 1.5)";
  ScrSensors s;
  ASSERT_EQ(parse(reordered, s), ScrServerMessage::kSensors);
  EXPECT_DOUBLE_EQ(s.speed_x, 55 / kKmhPerMs) << "the wire's km/h in m/s";
  EXPECT_EQ(s.track[18], 19);
  EXPECT_EQ(s.race_pos, 2);
  EXPECT_TRUE(s.has_pose);
  EXPECT_EQ(s.y, -20);
}

TEST(ScrProtocol, RecognisesControlMessagesWithTheReferenceServersTrailingNul) {
  ScrSensors s;
  EXPECT_EQ(parseScrServerMessage("***identified***\0", 17, s), ScrServerMessage::kIdentified);
  EXPECT_EQ(parse("***restart***", s), ScrServerMessage::kRestart);
  EXPECT_EQ(parse("***shutdown***", s), ScrServerMessage::kShutdown);
}

TEST(ScrProtocol, RefusesMalformedPacketsNamingTheProblem) {
  const std::string good = formatScrSensors(sampleSensors());
  expectRejected("", "empty");
  expectRejected("garbage", "unexpected character");
  expectRejected(good.substr(0, good.size() / 2), "");  // cut inside a group or before a sensor
  expectRejected(good.substr(0, good.size() - 3), "unbalanced");
  std::string no_speed = good;
  no_speed.erase(no_speed.find("(speedX"), no_speed.find(")", no_speed.find("(speedX")) - no_speed.find("(speedX") + 1);
  expectRejected(no_speed, "missing 'speedX'");
  std::string short_track = good;
  short_track.replace(short_track.find("(track 5.5 "), 11, "(track ");
  expectRejected(short_track, "'track' has 18 values, expected 19");
  std::string word = good;
  word.replace(word.find("(angle 0.125)"), 13, "(angle abc)");
  expectRejected(word, "'angle' holds a value that is not a number");
  std::string nan = good;
  nan.replace(nan.find("(angle 0.125)"), 13, "(angle nan)");
  expectRejected(nan, "non-finite");
  expectRejected(good + std::string(kScrMaxPacketBytes, ' '), "oversized");
  expectRejected("((angle 1))", "nested");
}

TEST(ScrProtocol, RandomlyDamagedPacketsAreParsedOrRefusedNeverCrash) {
  const std::string good = formatScrSensors(sampleSensors());
  std::mt19937_64 rng(2024);
  std::uniform_int_distribution<int> byte(0, 255);
  int refused = 0;
  for (int round = 0; round < 20000; ++round) {
    std::string packet = good;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      const size_t at = rng() % packet.size();
      switch (rng() % 3) {
        case 0:
          packet[at] = static_cast<char>(byte(rng));
          break;
        case 1:
          packet.erase(at, 1 + rng() % 20);
          break;
        default:
          packet.insert(at, 1, "()-. 0123e"[rng() % 10]);
          break;
      }
      if (packet.empty()) packet = "(";
    }
    ScrSensors s;
    try {
      parse(packet, s);
    } catch (const ScrParseError&) {
      ++refused;
    }
  }
  EXPECT_GT(refused, 10000);  // most damage must be noticed
}

TEST(ScrProtocol, CommandsAreClampedAndMissingFieldsTakeTheDefaults) {
  ScrCommand c;
  c.accel = 2.0;
  c.brake = -1.0;
  c.gear = 9;
  c.steer = -3.0;
  c.meta = true;
  const std::string text = formatScrCommand(c);
  EXPECT_EQ(text, "(accel 1)(brake 0)(gear 6)(steer -1)(clutch 0)(focus 0)(meta 1)");
  const ScrCommand back = parseScrCommand(text.data(), text.size());
  EXPECT_EQ(back.accel, 1.0);
  EXPECT_EQ(back.gear, 6);
  EXPECT_TRUE(back.meta);
  const ScrCommand partial = parseScrCommand("(accel 0.5)", 11);
  EXPECT_EQ(partial.accel, 0.5);
  EXPECT_EQ(partial.gear, 1);
  EXPECT_EQ(partial.brake, 0.0);
  EXPECT_FALSE(partial.meta);
  EXPECT_THROW(parseScrCommand("(accel", 6), ScrParseError);
}

// Our module's extension: sent only when a command holds, so other servers see the standard
// command; read as a whole number of ticks within [0, kScrMaxHold].
TEST(ScrProtocol, AHoldIsSentOnlyWhenThereIsOneAndReadWithinItsRange) {
  ScrCommand c;
  EXPECT_EQ(formatScrCommand(c).find("hold"), std::string::npos);
  c.hold = 3;
  const std::string text = formatScrCommand(c);
  EXPECT_NE(text.find("(hold 3)"), std::string::npos) << text;
  EXPECT_EQ(parseScrCommand(text.data(), text.size()).hold, 3);
  const auto hold = [](const std::string& t) { return parseScrCommand(t.data(), t.size()).hold; };
  EXPECT_EQ(hold("(accel 0.5)"), 0);
  EXPECT_EQ(hold("(hold 2.6)"), 3);
  EXPECT_EQ(hold("(hold -4)"), 0);
  EXPECT_EQ(hold("(hold 1e8)"), kScrMaxHold);
  EXPECT_THROW(hold("(hold x)"), ScrParseError);
  c.hold = 5000;
  EXPECT_NE(formatScrCommand(c).find("(hold 1000)"), std::string::npos);
}

// The held ticks' gearbox travels with the hold, and only when it is not the standard one.
TEST(ScrProtocol, UpshiftSpeedsTravelWithAHoldAndAreRefusedUnlessAscending) {
  ScrCommand c;
  c.gearbox.upshifts = kCar1Trb1RpmUpshifts;
  EXPECT_EQ(formatScrCommand(c).find("upshift"), std::string::npos) << "no hold, no extension";
  c.hold = 3;
  const std::string text = formatScrCommand(c);
  EXPECT_NE(text.find("(upshift 83 131 178 227 277)"), std::string::npos) << text;
  EXPECT_EQ(parseScrCommand(text.data(), text.size()).gearbox.upshifts, kCar1Trb1RpmUpshifts);
  c.gearbox.upshifts = kStandardUpshifts;
  EXPECT_EQ(formatScrCommand(c).find("upshift"), std::string::npos);
  EXPECT_EQ(parseScrCommand("(hold 3)", 8).gearbox.upshifts, kStandardUpshifts);
  const auto parse = [](const std::string& t) { return parseScrCommand(t.data(), t.size()); };
  EXPECT_THROW(parse("(hold 3)(upshift 50 80 110 140)"), ScrParseError);
  EXPECT_THROW(parse("(hold 3)(upshift 50 80 70 140 170)"), ScrParseError);
  EXPECT_THROW(parse("(hold 3)(upshift 0 80 110 140 170)"), ScrParseError);
  EXPECT_THROW(parse("(hold 3)(upshift 50 80 110 140 x)"), ScrParseError);
}

// The downshift margin travels with a hold when it is not 0; a negative or garbled one is refused.
TEST(ScrProtocol, TheDownshiftMarginTravelsWithAHold) {
  ScrCommand c;
  c.hold = 3;
  EXPECT_EQ(formatScrCommand(c).find("downshift"), std::string::npos) << "no margin, no extension";
  c.gearbox.downshift_margin = 7.5;
  const std::string text = formatScrCommand(c);
  EXPECT_NE(text.find("(downshift 7.5)"), std::string::npos) << text;
  EXPECT_DOUBLE_EQ(parseScrCommand(text.data(), text.size()).gearbox.downshift_margin, 7.5);
  EXPECT_DOUBLE_EQ(parseScrCommand("(hold 3)", 8).gearbox.downshift_margin, 0.0);
  const auto parse = [](const std::string& t) { return parseScrCommand(t.data(), t.size()); };
  EXPECT_THROW(parse("(hold 3)(downshift -1)"), ScrParseError);
  EXPECT_THROW(parse("(hold 3)(downshift x)"), ScrParseError);
}

// With a margin, the gear the car is in holds until the speed falls that far below the speed
// that shifts into it; upwards nothing changes, and a margin of 0 is the plain gearbox.
TEST(ScrProtocol, AutomaticGearsWithAMarginShiftDownOnlyBelowIt) {
  const auto gear = [](double kmh, int current, double margin) {
    return Gearbox{kCar1Trb1RpmUpshifts, margin}.gear(kmh / kKmhPerMs, current);
  };
  EXPECT_EQ(gear(130.9, 3, 10.0), 3) << "just shifted up at 131 km/h and lost speed in the shift";
  EXPECT_EQ(gear(130.9, 3, 0.0), 2) << "without a margin it shifts straight back";
  EXPECT_EQ(gear(121.5, 3, 10.0), 3);
  EXPECT_EQ(gear(120.9, 3, 10.0), 2) << "10 km/h below the upshift speed";
  EXPECT_EQ(gear(100.0, 5, 10.0), 2) << "braking hard, down several gears at once";
  EXPECT_EQ(gear(175.0, 5, 10.0), 4) << "down to the highest gear the margin keeps";
  EXPECT_EQ(gear(140.0, 2, 10.0), 3) << "upshifts as without a margin";
  EXPECT_EQ(gear(140.0, 0, 10.0), 3) << "from neutral: the speed's gear";
  for (double kmh = 0.0; kmh < 300.0; kmh += 0.5) {
    for (int current = -1; current <= 6; ++current) {
      ASSERT_EQ(gear(kmh, current, 0.0), automaticGear(kmh / kKmhPerMs, kCar1Trb1RpmUpshifts)) << kmh;
    }
  }
  EXPECT_TRUE((Gearbox{kCar1Trb1RpmUpshifts, 0.0}.valid()));
  EXPECT_FALSE((Gearbox{kCar1Trb1RpmUpshifts, -0.5}.valid()));
  EXPECT_FALSE((Gearbox{kCar1Trb1RpmUpshifts, std::nan("")}.valid()));
  EXPECT_THROW((Gearbox{kCar1Trb1RpmUpshifts, -0.5}.validate()), std::invalid_argument);
  EXPECT_THROW((Gearbox{{50, 50, 110, 140, 170}, 0.0}.validate()), std::invalid_argument);
}

TEST(ScrProtocol, AutomaticGearsShiftAtTheGivenSpeeds) {
  const double kmh = 1.0 / kKmhPerMs;
  EXPECT_EQ(automaticGear(0.0), 1);
  EXPECT_EQ(automaticGear(60 * kmh), 2);
  EXPECT_EQ(automaticGear(60 * kmh, kCar1Trb1RpmUpshifts), 1);
  EXPECT_EQ(automaticGear(100 * kmh), 3);
  EXPECT_EQ(automaticGear(100 * kmh, kCar1Trb1RpmUpshifts), 2);
  EXPECT_EQ(automaticGear(200 * kmh), 6);
  EXPECT_EQ(automaticGear(200 * kmh, kCar1Trb1RpmUpshifts), 4);
  EXPECT_EQ(automaticGear(300 * kmh, kCar1Trb1RpmUpshifts), 6);
  EXPECT_TRUE(upshiftsValid(kCar1Trb1RpmUpshifts));
  EXPECT_FALSE(upshiftsValid({50, 80, 110, 140, std::numeric_limits<double>::infinity()}));
  EXPECT_FALSE(upshiftsValid({50, 50, 110, 140, 170}));
}

TEST(ScrProtocol, InitCarriesTheTrackSensorAngles) {
  const auto angles = defaultScrTrackAngles();
  const std::string init = formatScrInit("SCR", angles);
  EXPECT_EQ(init, "SCR(init -90 -75 -60 -45 -30 -20 -15 -10 -5 0 5 10 15 20 30 45 60 75 90)");
  std::array<double, kScrTrackSensors> parsed{};
  ASSERT_TRUE(parseScrInit(init.data(), init.size(), "SCR", parsed));
  EXPECT_EQ(parsed, angles);
  auto custom = angles;
  custom[0] = -80;
  const std::string other = formatScrInit("SCR", custom);
  ASSERT_TRUE(parseScrInit(other.data(), other.size(), "SCR", parsed));
  EXPECT_EQ(parsed[0], -80);
  EXPECT_FALSE(parseScrInit(init.data(), init.size(), "BOT", parsed));
  ASSERT_TRUE(parseScrInit("SCR(init x y)", 13, "SCR", parsed));
  for (int i = 0; i < kScrTrackSensors; ++i)
    EXPECT_EQ(parsed[i], -90.0 + 10.0 * i) << "the reference server's fallback";
  ASSERT_TRUE(parseScrInit("SCR(init 1 2 3)", 15, "SCR", parsed));
  EXPECT_EQ(parsed[1], -80.0) << "too few angles: the fallback";
}

TEST(ScrProtocol, CommandsAreReadAsTheReferenceServerReadsThem) {
  // What public SCR clients send: five focus angles, a gear written "1.000", keys in their own
  // order, keys of their own, a key without a value.
  const std::string packet =
      "(meta 0)(gear 1.000)(steer -0.25)(focus -90 -45 0 45 90)(accel 0.75)(brake)"
      "(clutch 0.5)(note hello world)(+x 1)";
  const ScrCommand c = parseScrCommand(packet.data(), packet.size());
  EXPECT_EQ(c.gear, 1);
  EXPECT_EQ(c.steer, -0.25);
  EXPECT_EQ(c.focus, -90.0) << "the first of several values counts";
  EXPECT_EQ(c.accel, 0.75);
  EXPECT_EQ(c.brake, 0.0) << "a key without a value keeps the default";
  EXPECT_EQ(c.clutch, 0.5);
  EXPECT_FALSE(c.meta);
  const ScrCommand plus = parseScrCommand("(accel +0.5)", 12);
  EXPECT_EQ(plus.accel, 0.5);
  // A value of a read key that is not a number, or is far out of range, is still refused.
  EXPECT_THROW(parseScrCommand("(accel fast)", 12), ScrParseError);
  EXPECT_THROW(parseScrCommand("(steer 1e300)", 13), ScrParseError);
  EXPECT_THROW(parseScrCommand("(steer 0,5)", 11), ScrParseError);
}

TEST(ScrProtocol, HugeValuesAreRefusedNotTurnedIntoInfinity) {
  const std::string good = formatScrSensors(sampleSensors());
  std::string huge = good;
  huge.replace(huge.find("(angle 0.125)"), 13, "(angle 1e300)");
  expectRejected(huge, "'angle' holds a non-finite or out-of-range value");
  ScrSensors s;
  EXPECT_EQ(parse(good + "(extra 1e300 word)", s), ScrServerMessage::kSensors) << "an unknown group is skipped";
}

TEST(ScrProtocol, NumbersDoNotDependOnTheProcesssLocale) {
  // A German locale compiled into a private directory (glibc reads LOCPATH): printf would write
  // "0,5" there and strtod stop at the dot.
  const std::string dir = ::testing::TempDir() + "bamddpg_locale_" + std::to_string(::getpid());
  // localedef exits 4 for mere warnings about the source; the compiled locale is what counts.
  const std::string locale = dir + "/de_DE.UTF-8";
  const std::string make = "mkdir -p " + dir + " && localedef -i de_DE -f UTF-8 " + locale +
                           " > /dev/null 2>&1; test -f " + locale + "/LC_NUMERIC";
  ASSERT_EQ(std::system(make.c_str()), 0) << "localedef failed (Debian's locales package)";
  ::setenv("LOCPATH", dir.c_str(), 1);
  ASSERT_NE(std::setlocale(LC_ALL, "de_DE.UTF-8"), nullptr);
  char probe[16];
  std::snprintf(probe, sizeof(probe), "%.1f", 0.5);
  EXPECT_STREQ(probe, "0,5") << "the locale must be in effect for the test to mean anything";
  const ScrSensors sent = sampleSensors();
  const std::string text = formatScrSensors(sent);
  ScrSensors got;
  bool parsed = false;
  try {
    parsed = parse(text, got) == ScrServerMessage::kSensors;
  } catch (const ScrParseError& e) {
    ADD_FAILURE() << e.what();
  }
  const ScrCommand command = parseScrCommand("(accel 0.5)", 11);
  std::setlocale(LC_ALL, "C");
  ::unsetenv("LOCPATH");
  EXPECT_TRUE(parsed);
  EXPECT_EQ(command.accel, 0.5);
  EXPECT_NE(text.find("(angle 0.125)"), std::string::npos) << text;
  EXPECT_EQ(got.angle, sent.angle);
  EXPECT_EQ(got.dist_raced, sent.dist_raced);
}
