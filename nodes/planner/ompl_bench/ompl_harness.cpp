// OMPL side of the planner comparison (see README.md in this folder).
//
// Reads a plain-text world (written by the Rust `ompl_compare` bench from a scenario file, so
// both planners see the same geometry), runs OMPL's RRT* and RRTXstatic on it for each time
// budget and seed, and prints one JSON object per run on stdout. The robot is a disc of
// `robot_radius`; a state is valid when the disc lies inside the bounds and outside every
// polygon, as in folla's planner.
//
// World format (whitespace separated, one record per line):
//   bounds XMIN YMIN XMAX YMAX
//   robot_radius R
//   start X Y
//   goal X Y
//   polygon N X1 Y1 ... XN YN      (zero or more)
//
// Usage: ompl_harness WORLD PLANNER(rrtstar|rrtxstatic) BUDGET_S SEED [TARGET_COST]
// With TARGET_COST the planner stops as soon as its path costs at most that much (the
// "time to within 5 % of the optimum" measurement); BUDGET_S is then the give-up time.

#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTXstatic.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace ob = ompl::base;
namespace og = ompl::geometric;

struct Vec2 {
  double x, y;
};

struct World {
  double xmin = 0, ymin = 0, xmax = 0, ymax = 0, radius = 0;
  Vec2 start{0, 0}, goal{0, 0};
  std::vector<std::vector<Vec2>> polygons;
};

static bool read_world(const std::string &path, World &w, std::string &err) {
  std::ifstream in(path);
  if (!in) {
    err = "cannot open " + path;
    return false;
  }
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    std::istringstream ls(line);
    std::string key;
    if (!(ls >> key) || key[0] == '#') continue;
    bool ok = true;
    if (key == "bounds") {
      ok = static_cast<bool>(ls >> w.xmin >> w.ymin >> w.xmax >> w.ymax);
    } else if (key == "robot_radius") {
      ok = static_cast<bool>(ls >> w.radius);
    } else if (key == "start") {
      ok = static_cast<bool>(ls >> w.start.x >> w.start.y);
    } else if (key == "goal") {
      ok = static_cast<bool>(ls >> w.goal.x >> w.goal.y);
    } else if (key == "polygon") {
      int n = 0;
      ok = static_cast<bool>(ls >> n) && n >= 3;
      std::vector<Vec2> poly(ok ? n : 0);
      for (int i = 0; ok && i < n; ++i) ok = static_cast<bool>(ls >> poly[i].x >> poly[i].y);
      if (ok) w.polygons.push_back(poly);
    } else {
      ok = false;
    }
    if (!ok) {
      err = path + ":" + std::to_string(lineno) + ": malformed record '" + key + "'";
      return false;
    }
  }
  if (!(w.xmin < w.xmax && w.ymin < w.ymax && w.radius >= 0)) {
    err = path + ": bounds or robot_radius missing or invalid";
    return false;
  }
  return true;
}

static double segment_distance(Vec2 p, Vec2 a, Vec2 b) {
  double abx = b.x - a.x, aby = b.y - a.y;
  double len2 = abx * abx + aby * aby;
  double s = len2 > 0 ? ((p.x - a.x) * abx + (p.y - a.y) * aby) / len2 : 0.0;
  s = std::fmax(0.0, std::fmin(1.0, s));
  double dx = p.x - (a.x + s * abx), dy = p.y - (a.y + s * aby);
  return std::sqrt(dx * dx + dy * dy);
}

static bool inside(Vec2 p, const std::vector<Vec2> &poly) {
  bool in = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec2 &a = poly[j], &b = poly[i];
    if ((a.y > p.y) != (b.y > p.y)) {
      double x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
      if (p.x < x) in = !in;
    }
  }
  return in;
}

static bool disc_free(const World &w, Vec2 p) {
  if (p.x - w.radius < w.xmin || p.x + w.radius > w.xmax || p.y - w.radius < w.ymin ||
      p.y + w.radius > w.ymax)
    return false;
  for (const auto &poly : w.polygons) {
    if (inside(p, poly)) return false;
    for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++)
      if (segment_distance(p, poly[j], poly[i]) < w.radius) return false;
  }
  return true;
}

int main(int argc, char **argv) {
  if (argc < 5) {
    std::cerr << "usage: ompl_harness WORLD rrtstar|rrtxstatic BUDGET_S SEED [TARGET_COST]\n";
    return 2;
  }
  World world;
  std::string err;
  if (!read_world(argv[1], world, err)) {
    std::cerr << "ompl_harness: " << err << "\n";
    return 2;
  }
  const std::string planner_name = argv[2];
  const double budget = std::atof(argv[3]);
  const unsigned long seed = std::strtoul(argv[4], nullptr, 10);
  const bool has_target = argc > 5;
  const double target = has_target ? std::atof(argv[5]) : 0.0;

  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  ompl::RNG::setSeed(seed);

  auto space = std::make_shared<ob::RealVectorStateSpace>(2);
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0, world.xmin);
  bounds.setHigh(0, world.xmax);
  bounds.setLow(1, world.ymin);
  bounds.setHigh(1, world.ymax);
  space->setBounds(bounds);
  og::SimpleSetup ss(space);
  ss.setStateValidityChecker([&world](const ob::State *s) {
    const auto *r = s->as<ob::RealVectorStateSpace::StateType>();
    return disc_free(world, Vec2{r->values[0], r->values[1]});
  });
  // Edges are checked at 1 % of the space's extent (≈ 0.1 m in a 10 m room), close to the
  // half-cell sampling folla's planner uses on a 0.05 m grid.
  ss.getSpaceInformation()->setStateValidityCheckingResolution(0.01);

  ob::ScopedState<> start(space), goal(space);
  start[0] = world.start.x;
  start[1] = world.start.y;
  goal[0] = world.goal.x;
  goal[1] = world.goal.y;
  ss.setStartAndGoalStates(start, goal);

  auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(ss.getSpaceInformation());
  objective->setCostThreshold(ob::Cost(has_target ? target : 0.0));
  ss.setOptimizationObjective(objective);

  if (planner_name == "rrtstar") {
    ss.setPlanner(std::make_shared<og::RRTstar>(ss.getSpaceInformation()));
  } else if (planner_name == "rrtxstatic") {
    ss.setPlanner(std::make_shared<og::RRTXstatic>(ss.getSpaceInformation()));
  } else {
    std::cerr << "ompl_harness: unknown planner '" << planner_name << "'\n";
    return 2;
  }
  ss.setup();

  const auto t0 = std::chrono::steady_clock::now();
  ob::PlannerStatus status = ss.solve(budget);
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  double cost = std::numeric_limits<double>::infinity();
  bool exact = status == ob::PlannerStatus::EXACT_SOLUTION;
  if (exact) cost = ss.getSolutionPath().length();
  std::cout.precision(9);
  std::cout << "{\"planner\": \"" << planner_name << "\", \"budget_s\": " << budget
            << ", \"seed\": " << seed << ", \"solved\": " << (exact ? "true" : "false")
            << ", \"cost\": " << (exact ? std::to_string(cost) : std::string("null"))
            << ", \"elapsed_s\": " << elapsed
            << ", \"target_reached\": " << (has_target && exact && cost <= target ? "true" : "false")
            << "}" << std::endl;
  return 0;
}
