#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <vector>

#include "bamddpg/learning/bootstrap.h"

using namespace bamddpg;

namespace {
// Feeds `inserts` transitions into a sampler over a ring of `capacity` slots.
void fill(BootstrapSampler& sampler, Index capacity, int inserts) {
  for (int k = 0; k < inserts; ++k) {
    const Index slot = k % capacity;
    const Index stored = std::min<Index>(k + 1, capacity);
    sampler.onInsert(slot, stored, k >= capacity);
  }
}

void expectConsistent(const BootstrapSampler& sampler, Index stored) {
  for (int i = 0; i < sampler.members(); ++i) {
    const auto& in = sampler.subsample(i);
    const auto& out = sampler.complement(i);
    EXPECT_EQ(static_cast<Index>(in.size()), sampler.subsampleSize(stored));
    std::set<int32_t> all(in.begin(), in.end());
    EXPECT_EQ(all.size(), in.size()) << "duplicate in member " << i << "'s subsample";
    all.insert(out.begin(), out.end());
    EXPECT_EQ(static_cast<Index>(all.size()), stored) << "subsample and complement must partition the stored slots";
    EXPECT_EQ(*all.begin(), 0);
    EXPECT_EQ(*all.rbegin(), stored - 1);
  }
}
}  // namespace

TEST(Bootstrap, SubsamplesHaveExactSizeAndNoDuplicatesWhileFillingAndWrapping) {
  const Index capacity = 200;
  BootstrapSampler sampler(3, capacity, 0.25, 42);
  for (int k = 0; k < 700; ++k) {
    const Index stored = std::min<Index>(k + 1, capacity);
    sampler.onInsert(k % capacity, stored, k >= capacity);
    if (k % 37 == 0) expectConsistent(sampler, stored);
  }
  expectConsistent(sampler, capacity);
  EXPECT_EQ(sampler.subsample(0).size(), 50u);
}

TEST(Bootstrap, MembersGetDifferentSubsamples) {
  BootstrapSampler sampler(3, 1000, 0.1, 1);
  fill(sampler, 1000, 1000);
  std::vector<std::set<int32_t>> sets;
  for (int i = 0; i < 3; ++i) sets.emplace_back(sampler.subsample(i).begin(), sampler.subsample(i).end());
  for (int i = 0; i < 3; ++i) {
    for (int j = i + 1; j < 3; ++j) {
      std::vector<int32_t> common;
      std::set_intersection(sets[i].begin(), sets[i].end(), sets[j].begin(), sets[j].end(), std::back_inserter(common));
      // Independent 100-of-1000 subsets share 10 slots on average; identical ones would share 100.
      EXPECT_LT(common.size(), 30u);
    }
  }
}

TEST(Bootstrap, MinibatchesComeOnlyFromTheMembersOwnSubsample) {
  BootstrapSampler sampler(4, 500, 0.2, 3);
  fill(sampler, 500, 1300);
  Rng rng(5);
  std::vector<Index> slots(64);
  for (int member = 0; member < 4; ++member) {
    const std::set<int32_t> own(sampler.subsample(member).begin(), sampler.subsample(member).end());
    for (int batch = 0; batch < 200; ++batch) {
      sampler.sample(member, rng, 64, slots.data());
      for (Index slot : slots) ASSERT_TRUE(own.count(static_cast<int32_t>(slot))) << "member " << member;
    }
  }
}

TEST(Bootstrap, EverySlotIsEquallyLikelyToBeInASubsample) {
  // Over many independent samplers, each slot's inclusion frequency must be m/n, also for the
  // slots written long ago and those just overwritten by the ring.
  const Index capacity = 40;
  const int runs = 4000;
  std::vector<int> included(capacity, 0);
  for (int run = 0; run < runs; ++run) {
    BootstrapSampler sampler(1, capacity, 0.25, 1000 + run);
    fill(sampler, capacity, 97);
    for (int32_t slot : sampler.subsample(0)) ++included[static_cast<size_t>(slot)];
  }
  // Expected 1000 per slot; binomial sd about 27: 5 sd is 137.
  for (Index slot = 0; slot < capacity; ++slot) {
    EXPECT_NEAR(included[static_cast<size_t>(slot)], 1000, 137) << "slot " << slot;
  }
}

TEST(Bootstrap, FullRatioIsPlainReplay) {
  BootstrapSampler sampler(2, 30, 1.0, 8);
  fill(sampler, 30, 77);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(sampler.subsample(i).size(), 30u);
    EXPECT_TRUE(sampler.complement(i).empty());
  }
}

TEST(Bootstrap, SubsampleSizeRule) {
  BootstrapSampler sampler(1, 100, 0.3, 1);
  EXPECT_EQ(sampler.subsampleSize(0), 0);
  EXPECT_EQ(sampler.subsampleSize(1), 1);  // never empty once anything is stored
  EXPECT_EQ(sampler.subsampleSize(10), 3);
  EXPECT_EQ(sampler.subsampleSize(100), 30);
}

TEST(Bootstrap, RestoreRoundTripAndRejectsInconsistentLists) {
  BootstrapSampler sampler(2, 50, 0.5, 4);
  fill(sampler, 50, 60);
  BootstrapSampler copy(2, 50, 0.5, 99);
  copy.restore(50, {sampler.subsample(0), sampler.subsample(1)}, {sampler.complement(0), sampler.complement(1)});
  copy.generator() = sampler.generator();
  sampler.onInsert(10, 50, true);
  copy.onInsert(10, 50, true);
  EXPECT_EQ(copy.subsample(0), sampler.subsample(0));
  EXPECT_EQ(copy.subsample(1), sampler.subsample(1));

  auto bad = sampler.subsample(0);
  bad[0] = bad[1];  // a duplicate
  EXPECT_THROW(copy.restore(50, {bad, sampler.subsample(1)}, {sampler.complement(0), sampler.complement(1)}),
               std::invalid_argument);
  EXPECT_THROW(copy.restore(50, {sampler.subsample(0)}, {sampler.complement(0)}), std::invalid_argument);
  EXPECT_EQ(copy.subsample(0), sampler.subsample(0)) << "a failed restore must change nothing";
}

TEST(Bootstrap, RejectsInvalidSettings) {
  EXPECT_THROW(BootstrapSampler(0, 10, 0.5, 1), std::invalid_argument);
  EXPECT_THROW(BootstrapSampler(2, 0, 0.5, 1), std::invalid_argument);
  EXPECT_THROW(BootstrapSampler(2, 10, 0.0, 1), std::invalid_argument);
  EXPECT_THROW(BootstrapSampler(2, 10, 1.5, 1), std::invalid_argument);
}

namespace {
// Everything a later draw or insert reads: each member's two lists in order, and the generator.
struct SamplerState {
  std::vector<std::vector<int32_t>> in, out;
  Rng rng;
  Index stored;
  bool operator==(const SamplerState& o) const {
    return in == o.in && out == o.out && rng == o.rng && stored == o.stored;
  }
};
SamplerState stateOf(const BootstrapSampler& sampler) {
  SamplerState s{{}, {}, sampler.generator(), sampler.stored()};
  for (int i = 0; i < sampler.members(); ++i) {
    s.in.push_back(sampler.subsample(i));
    s.out.push_back(sampler.complement(i));
  }
  return s;
}
}  // namespace

// A round's inserts announced before its transitions exist and then taken back (one was refused)
// must leave no trace: while filling, at the wrap and once full, where inserts overwrite.
TEST(Bootstrap, RolledBackInsertsLeaveTheSubsamplesAsTheyWere) {
  const Index capacity = 60;
  for (int before : {0, 1, 25, 58, 59, 60, 143}) {
    BootstrapSampler sampler(3, capacity, 0.5, 9);
    fill(sampler, capacity, before);
    const SamplerState saved = stateOf(sampler);
    sampler.beginTentative();
    EXPECT_TRUE(sampler.tentative());
    for (int k = before; k < before + 3; ++k) {
      sampler.onInsert(k % capacity, std::min<Index>(k + 1, capacity), k >= capacity);
    }
    sampler.rollBack();
    EXPECT_FALSE(sampler.tentative());
    EXPECT_TRUE(stateOf(sampler) == saved) << "after " << before << " inserts";
    if (before > 0) expectConsistent(sampler, std::min<Index>(before, capacity));
    // And it goes on as a sampler that never saw them.
    BootstrapSampler untouched(3, capacity, 0.5, 9);
    fill(untouched, capacity, before + 2);
    for (int k = before; k < before + 2; ++k) {
      sampler.onInsert(k % capacity, std::min<Index>(k + 1, capacity), k >= capacity);
    }
    EXPECT_TRUE(stateOf(sampler) == stateOf(untouched)) << "after " << before << " inserts";
  }
}

TEST(Bootstrap, CommittedInsertsAreOrdinaryInserts) {
  BootstrapSampler plain(2, 40, 0.5, 3), committed(2, 40, 0.5, 3);
  fill(plain, 40, 57);
  fill(committed, 40, 54);
  committed.beginTentative();
  for (int k = 54; k < 57; ++k) committed.onInsert(k % 40, 40, true);
  committed.commit();
  EXPECT_TRUE(stateOf(committed) == stateOf(plain));
  EXPECT_THROW(committed.rollBack(), std::logic_error);
  committed.beginTentative();
  EXPECT_THROW(committed.beginTentative(), std::logic_error);
}
