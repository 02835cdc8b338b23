#pragma once
/// The geometry of [slope_tank]: a release box on a slope above a tank of still water
/// (turbidity.md §4.3; the McLeod et al. 1999 experiment).
///
///   y
///   ^   back wall                                              end wall
///   |   |~~~~~| release box (turbid water, gate at its right side)   |
///   |   |_____ \                                                     |
///   0 ---------\-- shoreline x = 0 ---- still water, y = 0 ------------|
///   |            \  slope                                            |
///   |             \______________________ floor y = -water_depth ____|
///                 toe
///
/// One wall polyline runs from the top of the back wall down to the slope, along the slope to
/// the toe, along the floor and up the end wall. The fluid blocks are "release" (the box
/// above the slope, limited to round(release_volume / d0^2) particles) and "ambient"
/// (x from 0 to tank_length, y from -water_depth to 0, clipped by the slope). Two deposit
/// probes split the deposit at the toe: slope_deposit_mass (x < toe) and floor_deposit_mass.
#include <string>

#include "case/case.h"

namespace nigori {

/// Appends the walls, fluid blocks and probes of c.slopeTank to c.sim (recording them in
/// c.generated). Returns "" or what is wrong with the geometry.
std::string BuildSlopeTank(Case& c);

}  // namespace nigori
