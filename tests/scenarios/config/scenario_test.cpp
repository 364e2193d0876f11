#include "scenarios/config/scenario.h"

#include <cstdio>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "des/error.h"

namespace cosearch::scenarios {
namespace {

/// The InputError message for `text` as scenario "t.ini" (empty when it parses).
std::string error_of(const std::string& text, const std::vector<Override>& ov = {}) {
  try {
    (void)Scenario::parse(text, "t.ini", ov);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Scenario, DefaultsAreTheSpecDefaults) {
  const Scenario s = Scenario::defaults();
  EXPECT_EQ(s.mission.uav.count, 3);
  EXPECT_DOUBLE_EQ(s.mission.area.width_m, 5000);
  EXPECT_DOUBLE_EQ(s.radio.tx_power_dbm, 23);
  EXPECT_DOUBLE_EQ(s.radio.jammer.power_dbm, 60);
  EXPECT_EQ(s.radio.channels, 16);
  EXPECT_EQ(s.radio.upload_slots, 10);
  EXPECT_EQ(s.mission.tpm.targets, 15);
  EXPECT_EQ(s.mission.max_cycles, 500);
  EXPECT_EQ(s.run.trace, des::TraceLevel::kCycles);
  EXPECT_DOUBLE_EQ(s.radio.area_side_m, 5000);
}

TEST(Scenario, SectionsKeysCommentsAndOverrides) {
  const Scenario s = Scenario::parse(
      "# comment\n[jammer]\ncount = 5   # five\n; another comment\n[radio]\nrssi_model = uav\n"
      "[uav]\nstart_cells = 1,2; 3,4; 5,6\n",
      "t.ini", {{"jammer.count", "4"}, {"run.seed", "99"}});
  EXPECT_EQ(s.radio.jammer.count, 4);  // the override wins over the file
  EXPECT_EQ(s.radio.rssi_model, radio::RssiModel::kUav);
  ASSERT_EQ(s.mission.uav.start_cells.size(), 3u);
  EXPECT_EQ(s.mission.uav.start_cells[2], (mission::Cell{5, 6}));
  EXPECT_EQ(s.run.seed, 99u);
  EXPECT_EQ(s.origins.at("radio.rssi_model").where, "t.ini:6");
  EXPECT_EQ(s.origins.at("jammer.count").where, "--jammer.count");
  EXPECT_EQ(s.overrides_text(), "jammer.count=4 run.seed=99");
}

TEST(Scenario, ACommentCharacterRightAfterTheEqualsSignStartsAComment) {
  // Found by the fuzzer: `spectrum =#random` used to read as the value "#random", which the
  // resolved text then wrote as `spectrum = #random`, a comment.
  const Scenario s = Scenario::parse("[run]\nspectrum =#random\nsearch = lawn#mower\n", "t.ini");
  EXPECT_EQ(s.run.spectrum, "");
  EXPECT_EQ(s.run.search, "lawn#mower");  // inside a value `#` is an ordinary character
  EXPECT_EQ(Scenario::parse(s.resolved_text(), "r.ini").resolved_text(), s.resolved_text());
}

TEST(Scenario, OverrideValuesMustReadBackFromTheResolvedText) {
  // Found by the fuzzer: an override value "#x" was stored and then read back as a comment.
  EXPECT_EQ(error_of("", {{"run.spectrum", "#x"}}),
            "--run.spectrum: run.spectrum = \"#x\": a value may not hold # or ; at its start or "
            "after a space or = (they start comments)");
  // Found by the fuzzer too: inside the value, "=;" read back as the start of a comment.
  EXPECT_EQ(error_of("", {{"run.spectrum", ":g grsectrum =;ran4"}}),
            "--run.spectrum: run.spectrum = \":g grsectrum =;ran4\": a value may not hold # or ; "
            "at its start or after a space or = (they start comments)");
  EXPECT_NE(error_of("", {{"run.search", "a #b"}}).find("start comments"), std::string::npos);
  // A ; inside a list, as in "x,y; x,y", is not a comment and reads back.
  EXPECT_EQ(Scenario::defaults({{"jammer.positions_m", "100,100;900,900;2000,2000"}}).radio.jammer.positions_m.size(), 3u);
  EXPECT_NE(error_of("", {{"run.search", "a\nb"}}).find("control character"), std::string::npos);
}

TEST(Scenario, ResolvedTextReadsBackToTheSameScenario) {
  const Scenario a = Scenario::parse("[jammer]\ndwell_slots = 1.3\nhop_offset_slots = 0.3\n"
                                     "positions_m = 100,200; 300.5,400\n[tpm]\nprior_error_sigma = 0.7\n",
                                     "t.ini", {{"jammer.count", "2"}});
  const Scenario b = Scenario::parse(a.resolved_text(), "resolved.ini");
  EXPECT_EQ(a.resolved_text(), b.resolved_text());
  EXPECT_EQ(b.radio.jammer.positions_m.size(), 2u);
  EXPECT_DOUBLE_EQ(b.radio.jammer.positions_m[1].x_m, 300.5);
  EXPECT_DOUBLE_EQ(b.radio.jammer.dwell_slots, 1.3);
}

TEST(Scenario, UnknownKeyNamesFileLineAndKey) {
  EXPECT_EQ(error_of("[radio]\n\ntx_power = 23\n"),
            "t.ini:3: radio.tx_power = \"23\": unknown key; did you mean radio.tx_power_dbm?");
  EXPECT_EQ(error_of("[radar]\nx = 1\n"),
            "t.ini:1: unknown section [radar] (sections: area, uav, sensor, tpm, timing, radio, "
            "jammer, learning, run)");
}

TEST(Scenario, WrongTypeNamesWhatIsExpected) {
  EXPECT_EQ(error_of("[jammer]\npower_dbm = abc\n"),
            "t.ini:2: jammer.power_dbm = \"abc\": expected a number in dBm");
  EXPECT_EQ(error_of("[uav]\ncount = 2.5\n"), "t.ini:2: uav.count = \"2.5\": expected a whole number");
  EXPECT_EQ(error_of("[tpm]\nfreeze_resolved = maybe\n"),
            "t.ini:2: tpm.freeze_resolved = \"maybe\": expected true or false");
  EXPECT_EQ(error_of("[tpm]\nlayout_seed = -3\n"),
            "t.ini:2: tpm.layout_seed = \"-3\": expected a whole number in [0, 2^64)");
  EXPECT_EQ(error_of("[run]\ntrace = everything\n"),
            "t.ini:2: run.trace = \"everything\": expected one of summary, cycles, full");
}

TEST(Scenario, LayoutSeedIsUnsetByDefaultAndWhenEmpty) {
  EXPECT_FALSE(Scenario::defaults().mission.tpm.layout_seed.has_value());
  const Scenario fixed = Scenario::parse("[tpm]\nlayout_seed = 12\n", "t.ini");
  EXPECT_EQ(fixed.mission.tpm.layout_seed, std::optional<std::uint64_t>{12});
  EXPECT_FALSE(Scenario::parse("[tpm]\nlayout_seed =\n", "t.ini").mission.tpm.layout_seed);
}

TEST(Scenario, ProbabilityOutsideItsRange) {
  EXPECT_EQ(error_of("[sensor]\np_d = 1.3\n"), "t.ini:2: sensor.p_d = \"1.3\": must be in (0, 1)");
  EXPECT_NE(error_of("[radio]\ntau_0 = -0.1\n").find("t.ini:2: radio.tau_0 = \"-0.1\""),
            std::string::npos);
}

TEST(Scenario, NonPositiveLinearQuantities) {
  // Bandwidth and carrier are linear quantities (Hz): zero or negative is refused.
  EXPECT_NE(error_of("[radio]\nbandwidth_hz = -1e6\n").find("t.ini:2: radio.bandwidth_hz"),
            std::string::npos);
  EXPECT_NE(error_of("[radio]\ncarrier_hz = 0\n").find("radio.carrier_hz"), std::string::npos);
}

TEST(Scenario, ZeroUploadSlots) {
  EXPECT_EQ(error_of("[radio]\nupload_slots = 0\n"),
            "t.ini:2: radio.upload_slots = \"0\": must be >= 1");
}

TEST(Scenario, MoreUavsThanCells) {
  EXPECT_EQ(error_of("[uav]\ncount = 700\nstart_cells =\n"),
            "t.ini:2: uav.count = \"700\": more UAVs than the 625 cells of the grid");
}

TEST(Scenario, AreaTooLargeForTheGridIndices) {
  // Found by the fuzzer: a 2.4e11 m side made 1.2e9 x 25 cells and overflowed int indices.
  const std::string e = error_of("[area]\nwidth_m = 240518168000\n");
  EXPECT_NE(e.find("area.width_m"), std::string::npos) << e;
  EXPECT_NE(e.find("more than 4096 cells along x"), std::string::npos) << e;
}

TEST(Scenario, JammerOutsideTheArea) {
  EXPECT_EQ(error_of("[jammer]\ncount = 2\npositions_m = 100,100; 6000,100\n"),
            "t.ini:3: jammer.positions_m = \"(6000, 100)\": must lie inside the area");
}

TEST(Scenario, EveryProblemIsReportedOnItsOwnLine) {
  const std::string e = error_of("[sensor]\np_d = 1.5\n[radio]\nupload_slots = 0\n");
  EXPECT_NE(e.find("t.ini:2: sensor.p_d = \"1.5\""), std::string::npos);
  EXPECT_NE(e.find("t.ini:4: radio.upload_slots = \"0\""), std::string::npos);
  EXPECT_NE(e.find("\nerror: "), std::string::npos);  // the second problem on a line of its own
}

TEST(Scenario, MalformedLinesAndDuplicates) {
  EXPECT_EQ(error_of("[radio]\nchannels 16\n"), "t.ini:2: expected 'key = value', got 'channels 16'");
  EXPECT_EQ(error_of("channels = 16\n"), "t.ini:1: channels = \"16\": key outside a [section]");
  EXPECT_EQ(error_of("[radio]\nchannels = 16\nchannels = 8\n"),
            "t.ini:3: radio.channels = \"8\": duplicate key (first set on line 2)");
  EXPECT_EQ(error_of("[radio\n"), "t.ini:1: malformed section header '[radio'");
}

TEST(Scenario, OverridesAreValidatedAndNamed) {
  EXPECT_EQ(error_of("", {{"jammer.count", "-2"}}).substr(0, 33), "--jammer.count: jammer.count = \"-");
  EXPECT_EQ(parse_override("--radio.rssi_model=uav").key, "radio.rssi_model");
  EXPECT_EQ(parse_override("radio.rssi_model=uav").value, "uav");
  EXPECT_THROW(parse_override("--nodot=1"), InputError);
  EXPECT_THROW(parse_override("--radio.channels"), InputError);
}

TEST(Scenario, LearningNetworksAreKeys) {
  const Scenario s = Scenario::parse("[learning]\nsearch_conv = 8\nsearch_hidden = 32, 16\n", "t.ini");
  EXPECT_EQ(s.learning.search_conv, (std::vector<int>{8}));
  EXPECT_EQ(s.learning.search_hidden, (std::vector<int>{32, 16}));
  EXPECT_EQ(s.learning.spectrum_hidden, (std::vector<int>{64, 64}));  // the paper's default
  EXPECT_EQ(error_of("[learning]\nsearch_hidden = 32, 0\n"),
            "t.ini:2: learning.search_hidden = \"32, 0\": expected positive layer widths, \"64, 64\"");
  EXPECT_EQ(error_of("[learning]\nsearch_critic_lr = 2\n"),
            "t.ini:2: learning.search_critic_lr = \"2\": must be in (0, 1)");
  EXPECT_EQ(Scenario::defaults().learning.search_obs, SearchObs::kEgo);
  EXPECT_EQ(Scenario::parse("[learning]\nsearch_obs = map\n", "t.ini").learning.search_obs, SearchObs::kMap);
  EXPECT_EQ(Scenario::defaults().learning.search_time_cost, 0.003);
  EXPECT_EQ(Scenario::defaults().learning.search_conv, (std::vector<int>{8, 8}));
  EXPECT_EQ(error_of("[learning]\nsearch_obs = egocentric\n"),
            "t.ini:2: learning.search_obs = \"egocentric\": expected one of map, ego");
  EXPECT_EQ(error_of("[learning]\nsearch_time_cost = -0.01\n"),
            "t.ini:2: learning.search_time_cost = \"-0.01\": must be a finite number >= 0");
  // The lever keys of issue 15: off by default (the paper's o_i, reward and networks).
  EXPECT_FALSE(Scenario::defaults().learning.search_teammates);
  EXPECT_FALSE(Scenario::defaults().learning.share_parameters);
  EXPECT_EQ(Scenario::defaults().learning.search_shaping, 0.0);
  EXPECT_EQ(error_of("[learning]\nsearch_obs = map\nsearch_teammates = true\n"),
            "t.ini:3: learning.search_teammates = \"true\": needs learning.search_obs = ego");
  EXPECT_FALSE(Scenario::defaults().learning.search_teammate_headings);
  EXPECT_EQ(Scenario::defaults().learning.anchor_teacher, "");  // the imitation teacher's
  EXPECT_EQ(
      Scenario::parse("[learning]\nanchor_teacher = rollout\n", "t.ini").learning.anchor_teacher,
      "rollout");
  EXPECT_EQ(error_of("[learning]\nanchor_teacher = lawnmower\n"),
            "t.ini:2: learning.anchor_teacher = \"lawnmower\": expected greedy, tour, rollout, "
            "oracle-tour or nothing");
  EXPECT_EQ(
      error_of("[learning]\nimitation_teacher = \n"),
      "t.ini:2: learning.imitation_teacher = \"\": expected greedy, tour, rollout or oracle-tour");
  EXPECT_EQ(error_of("[learning]\nsearch_teammate_headings = true\n"),
            "t.ini:2: learning.search_teammate_headings = \"true\": needs "
            "learning.search_teammates = true");
  EXPECT_EQ(error_of("[learning]\nsearch_shaping = -1\n"),
            "t.ini:2: learning.search_shaping = \"-1\": must be a finite number >= 0");
}

TEST(Scenario, LearnerHyperparametersAreKeysWithRanges) {
  const Scenario d = Scenario::defaults();
  EXPECT_EQ(d.learning.q_buffer_steps, 50000);
  EXPECT_EQ(d.learning.ppo_epochs, 15);
  EXPECT_EQ(d.learning.q_epsilon_anneal, 0.05);
  const Scenario s = Scenario::parse(
      "[learning]\nq_update_every = 2\nq_minibatches = 4\nppo_entropy_coef = 0.02\n"
      "q_double = false\ngamma = 0.95\n", "t.ini");
  EXPECT_EQ(s.learning.q_update_every, 2);
  EXPECT_EQ(s.learning.q_minibatches, 4);
  EXPECT_EQ(s.learning.ppo_entropy_coef, 0.02);
  EXPECT_FALSE(s.learning.q_double);
  EXPECT_EQ(s.learning.gamma, 0.95);
  // The resolved text (stored with every run) carries them, and reads back.
  const std::string text = s.resolved_text();
  EXPECT_NE(text.find("q_minibatches = 4"), std::string::npos) << text;
  EXPECT_EQ(Scenario::parse(text, "r.ini").learning.q_update_every, 2);
  EXPECT_EQ(error_of("[learning]\nq_batch_size = 0\n"),
            "t.ini:2: learning.q_batch_size = \"0\": must be in [1, 65536]");
  EXPECT_EQ(error_of("[learning]\ngamma = 1.5\n"),
            "t.ini:2: learning.gamma = \"1.5\": must be in [0, 1]");
  EXPECT_EQ(error_of("[learning]\nq_buffer_steps = 100\nq_learning_starts = 500\n"),
            "t.ini:3: learning.q_learning_starts = \"500\": must be in [1, 100]");
  EXPECT_EQ(error_of("[learning]\nppo_clip = 0\n"),
            "t.ini:2: learning.ppo_clip = \"0\": must be in (0, 1)");
}

TEST(Scenario, UnreadableFile) {
  try {
    (void)Scenario::load("/nonexistent/dir/x.ini");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/dir/x.ini: cannot read the scenario file");
  }
}

TEST(Scenario, ShippedScenariosAllLoad) {
  for (const char* name : {"paper", "no_jammers", "jammers_1", "jammers_6", "phases_aligned",
                           "phases_spread", "phases_explicit", "slow_sweep", "random_hopping",
                           "reactive", "big_area", "prior_error"}) {
    const std::string path = std::string(COSEARCH_SOURCE_DIR) + "/scenarios/" + name + ".ini";
    EXPECT_NO_THROW((void)Scenario::load(path)) << path;
  }
  // paper.ini spells out the defaults: the same scenario.
  const Scenario paper = Scenario::load(std::string(COSEARCH_SOURCE_DIR) + "/scenarios/paper.ini");
  Scenario defaults = Scenario::defaults({{"uav.start_cells", "0,0; 12,0; 24,0"}});
  EXPECT_EQ(paper.resolved_text(), defaults.resolved_text());
  const Scenario big = Scenario::load(std::string(COSEARCH_SOURCE_DIR) + "/scenarios/big_area.ini");
  EXPECT_DOUBLE_EQ(big.mission.area.width_m / big.mission.area.cell_m, 50.0);
  EXPECT_EQ(big.mission.uav.count, 6);
}

}  // namespace
}  // namespace cosearch::scenarios
