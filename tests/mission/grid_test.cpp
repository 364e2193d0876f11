#include "mission/grid.h"

#include <vector>

#include <gtest/gtest.h>

namespace cosearch::mission {
namespace {

const Grid kGrid{25, 25};

UavState uav_at(Cell c, int last_heading, bool unconstrained = false) {
  UavState u;
  u.cell = c;
  u.last_heading = last_heading;
  u.unconstrained = unconstrained;
  return u;
}

ActionMask mask_of(std::initializer_list<int> headings) {
  std::uint16_t bits = 0;
  for (int d : headings) bits = static_cast<std::uint16_t>(bits | (1U << d));
  if (bits == 0) bits = 1U << kHover;
  return ActionMask{bits};
}

// For each cell and last heading d the allowed set is {d-1, d, d+1} mod 8 intersected with
// the headings whose next cell is in the grid (by hand below); empty -> hover alone.
struct EdgeCase {
  const char* name;
  Cell cell;
  std::vector<std::vector<int>> allowed;  // indexed by last heading 0..7
};

TEST(ActionMask, CornersAndEdgesForEveryLastHeading) {
  const std::vector<EdgeCase> cases = {
      // SW corner: in-grid {E, NE, N} = {0, 1, 2}.
      {"SW (0,0)", {0, 0}, {{0, 1}, {0, 1, 2}, {1, 2}, {2}, {}, {}, {}, {0}}},
      // SE corner: in-grid {N, NW, W} = {2, 3, 4}.
      {"SE (24,0)", {24, 0}, {{}, {2}, {2, 3}, {2, 3, 4}, {3, 4}, {4}, {}, {}}},
      // NE corner: in-grid {W, SW, S} = {4, 5, 6}.
      {"NE (24,24)", {24, 24}, {{}, {}, {}, {4}, {4, 5}, {4, 5, 6}, {5, 6}, {6}}},
      // NW corner: in-grid {S, SE, E} = {6, 7, 0}.
      {"NW (0,24)", {0, 24}, {{7, 0}, {0}, {}, {}, {}, {6}, {6, 7}, {6, 7, 0}}},
      // South edge: in-grid {0, 1, 2, 3, 4}.
      {"S (12,0)", {12, 0}, {{0, 1}, {0, 1, 2}, {1, 2, 3}, {2, 3, 4}, {3, 4}, {4}, {}, {0}}},
      // North edge: in-grid {4, 5, 6, 7, 0}.
      {"N (12,24)", {12, 24}, {{7, 0}, {0}, {}, {4}, {4, 5}, {4, 5, 6}, {5, 6, 7}, {6, 7, 0}}},
      // West edge: in-grid {6, 7, 0, 1, 2}.
      {"W (0,12)", {0, 12}, {{7, 0, 1}, {0, 1, 2}, {1, 2}, {2}, {}, {6}, {6, 7}, {6, 7, 0}}},
      // East edge: in-grid {2, 3, 4, 5, 6}.
      {"E (24,12)", {24, 12}, {{}, {2}, {2, 3}, {2, 3, 4}, {3, 4, 5}, {4, 5, 6}, {5, 6}, {6}}},
  };
  for (const EdgeCase& c : cases) {
    for (int d = 0; d < 8; ++d) {
      std::uint16_t bits = 0;
      for (int h : c.allowed[static_cast<std::size_t>(d)])
        bits = static_cast<std::uint16_t>(bits | (1U << h));
      if (bits == 0) bits = 1U << kHover;
      const UavState uav{
          .cell = c.cell, .last_heading = d, .hovered = false, .unconstrained = false};
      EXPECT_EQ(action_mask(uav, kGrid).bits, bits) << c.name << " last heading " << d;
    }
  }
}

TEST(ActionMask, InteriorAllowsExactlyTheThreeHeadingsWithin45Degrees) {
  const UavState uav{.cell = {10, 10}, .last_heading = 0, .hovered = false, .unconstrained = false};
  EXPECT_EQ(action_mask(uav, kGrid), mask_of({7, 0, 1}));
}

TEST(ActionMask, AtEpisodeStartEveryInGridHeadingIsAllowed) {
  // Default UavState is unconstrained: the SW corner allows E, NE, N whatever the heading.
  UavState uav = uav_at({0, 0}, 5, /*unconstrained=*/true);
  EXPECT_EQ(action_mask(uav, kGrid), mask_of({0, 1, 2}));
  uav.cell = {10, 10};
  EXPECT_EQ(action_mask(uav, kGrid).bits, 0xFF);  // all eight, no hover
}

TEST(ActionMask, HoverOnlyWhenNoHeadingIsAllowed) {
  for (int y = 0; y < kGrid.ny; ++y) {
    for (int x = 0; x < kGrid.nx; ++x) {
      for (int d = 0; d < 8; ++d) {
        const UavState uav{
            .cell = {x, y}, .last_heading = d, .hovered = false, .unconstrained = false};
        const ActionMask m = action_mask(uav, kGrid);
        const bool any_heading = (m.bits & 0xFF) != 0;
        EXPECT_NE(m.allows(kHover), any_heading) << x << "," << y << " d=" << d;
      }
    }
  }
}

TEST(ApplyAction, HoverLiftsTheTurnLimitAndKeepsTheCell) {
  // At the SW corner heading S, nothing but hover is allowed; after it E, NE, N all are.
  const UavState uav{.cell = {0, 0}, .last_heading = 6, .hovered = false, .unconstrained = false};
  ASSERT_EQ(action_mask(uav, kGrid), mask_of({}));
  const UavState next = apply_action(uav, kHover);
  EXPECT_EQ(next.cell, (Cell{0, 0}));
  EXPECT_TRUE(next.hovered);
  EXPECT_EQ(action_mask(next, kGrid), mask_of({0, 1, 2}));
  const UavState moved = apply_action(next, 1);
  EXPECT_EQ(moved.cell, (Cell{1, 1}));
  EXPECT_EQ(moved.last_heading, 1);
  EXPECT_FALSE(moved.unconstrained);
  EXPECT_EQ(action_mask(moved, kGrid), mask_of({0, 1, 2}));
}

TEST(ApplyAction, StepsFollowTheZTable) {
  // Z = [1,0],[1,1],[0,1],[-1,1],[-1,0],[-1,-1],[0,-1],[1,-1] (MODEL §3).
  const Cell expected[8] = {{11, 10}, {11, 11}, {10, 11}, {9, 11},
                            {9, 10},  {9, 9},   {10, 9},  {11, 9}};
  for (int d = 0; d < 8; ++d) {
    EXPECT_EQ(apply_action(uav_at({10, 10}, 0), static_cast<Action>(d)).cell, expected[d]);
  }
}

TEST(StartCells, ThreeUavsStartAtTheSouthCornersAndMiddle) {
  const auto three = default_start_cells(3, kGrid);
  EXPECT_EQ(three, (std::vector<Cell>{{0, 0}, {12, 0}, {24, 0}}));
  EXPECT_EQ(default_start_cells(1, kGrid), (std::vector<Cell>{{12, 0}}));
  // 5 UAVs: x = round(i * 24 / 4) = 0, 6, 12, 18, 24.
  EXPECT_EQ(default_start_cells(5, kGrid),
            (std::vector<Cell>{{0, 0}, {6, 0}, {12, 0}, {18, 0}, {24, 0}}));
  EXPECT_EQ(make_grid(AreaConfig{}).cells(), 625);
}

}  // namespace
}  // namespace cosearch::mission
