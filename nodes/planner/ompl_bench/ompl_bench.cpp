// OMPL side of the planner comparison: RRT* and RRTXstatic on the world file shared with
// folla's `cargo bench --bench compare`, point robot, path-length objective, exact segment
// motion checks. Prints path cost at 0.1, 0.5 and 2 s and the first time the cost is within
// 5 % of the given optimum.
//
// usage: ompl_bench WORLD {rrtstar|rrtx} SEED OPTIMUM
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/geometric/planners/rrt/RRTXstatic.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/RandomNumbers.h>
#include <ompl/util/Console.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace ob = ompl::base;
namespace og = ompl::geometric;

struct Block { double x0, y0, x1, y1; };
struct World { double b[4]; double start[2], goal[2]; std::vector<Block> blocks; };

static bool read_world(const char *path, World &w) {
    std::ifstream in(path);
    if (!in) return false;
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream s(line);
        std::string k;
        if (!(s >> k) || k[0] == '#') continue;
        if (k == "bounds") s >> w.b[0] >> w.b[1] >> w.b[2] >> w.b[3];
        else if (k == "start") s >> w.start[0] >> w.start[1];
        else if (k == "goal") s >> w.goal[0] >> w.goal[1];
        else if (k == "block") { Block b; s >> b.x0 >> b.y0 >> b.x1 >> b.y1; w.blocks.push_back(b); }
    }
    return true;
}

// Same rule as folla's tests: a segment is blocked when it crosses a block's open interior.
static bool crosses_interior(double px, double py, double qx, double qy, const Block &b) {
    double dx = qx - px, dy = qy - py, t0 = 0, t1 = 1;
    double p[4] = {-dx, dx, -dy, dy}, q[4] = {px - b.x0, b.x1 - px, py - b.y0, b.y1 - py};
    for (int i = 0; i < 4; ++i) {
        if (p[i] == 0) { if (q[i] < 0) return false; }
        else { double t = q[i] / p[i]; if (p[i] < 0) t0 = std::max(t0, t); else t1 = std::min(t1, t); }
    }
    if (t1 - t0 <= 1e-12) return false;
    double m = 0.5 * (t0 + t1), mx = px + dx * m, my = py + dy * m;
    return mx > b.x0 + 1e-12 && mx < b.x1 - 1e-12 && my > b.y0 + 1e-12 && my < b.y1 - 1e-12;
}

class SegmentValidator : public ob::MotionValidator {
public:
    SegmentValidator(const ob::SpaceInformationPtr &si, const World &w) : ob::MotionValidator(si), w_(w) {}
    bool checkMotion(const ob::State *a, const ob::State *b) const override {
        const double *p = a->as<ob::RealVectorStateSpace::StateType>()->values;
        const double *q = b->as<ob::RealVectorStateSpace::StateType>()->values;
        if (!si_->isValid(b)) { invalid_++; return false; }
        for (const Block &k : w_.blocks)
            if (crosses_interior(p[0], p[1], q[0], q[1], k)) { invalid_++; return false; }
        valid_++;
        return true;
    }
    bool checkMotion(const ob::State *a, const ob::State *b, std::pair<ob::State *, double> &last) const override {
        bool ok = checkMotion(a, b);
        if (!ok) { if (last.first) si_->copyState(last.first, a); last.second = 0.0; }
        return ok;
    }
private:
    const World &w_;
};

int main(int argc, char **argv) {
    if (argc != 5) { std::fprintf(stderr, "usage: %s WORLD {rrtstar|rrtx} SEED OPTIMUM\n", argv[0]); return 2; }
    World w;
    if (!read_world(argv[1], w)) { std::fprintf(stderr, "cannot read %s\n", argv[1]); return 2; }
    std::string which = argv[2];
    ompl::RNG::setSeed(std::stoul(argv[3]));
    double optimum = std::stod(argv[4]);
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);

    auto space = std::make_shared<ob::RealVectorStateSpace>(2);
    ob::RealVectorBounds bounds(2);
    bounds.setLow(0, w.b[0]); bounds.setHigh(0, w.b[2]);
    bounds.setLow(1, w.b[1]); bounds.setHigh(1, w.b[3]);
    space->setBounds(bounds);
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker([&w](const ob::State *s) {
        const double *p = s->as<ob::RealVectorStateSpace::StateType>()->values;
        if (!(p[0] > w.b[0] && p[0] < w.b[2] && p[1] > w.b[1] && p[1] < w.b[3])) return false;
        for (const Block &k : w.blocks)
            if (p[0] > k.x0 && p[0] < k.x1 && p[1] > k.y0 && p[1] < k.y1) return false;
        return true;
    });
    si->setMotionValidator(std::make_shared<SegmentValidator>(si, w));
    si->setup();

    ob::ScopedState<> start(space), goal(space);
    start[0] = w.start[0]; start[1] = w.start[1];
    goal[0] = w.goal[0]; goal[1] = w.goal[1];
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    pdef->setStartAndGoalStates(start, goal);
    pdef->setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si));

    ob::PlannerPtr planner;
    if (which == "rrtstar") planner = std::make_shared<og::RRTstar>(si);
    else if (which == "rrtx") planner = std::make_shared<og::RRTXstatic>(si);
    else { std::fprintf(stderr, "unknown planner %s\n", which.c_str()); return 2; }
    planner->setProblemDefinition(pdef);
    planner->setup();

    const double checkpoints[3] = {0.1, 0.5, 2.0};
    double cost_at[3] = {NAN, NAN, NAN};
    double t_within = NAN;
    int next = 0;
    const double step = 0.01;
    auto t_start = std::chrono::steady_clock::now();
    while (next < 3) {
        planner->solve(ob::timedPlannerTerminationCondition(step));
        double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
        double cost = NAN;
        if (pdef->hasExactSolution())
            cost = pdef->getSolutionPath()->as<og::PathGeometric>()->length();
        if (std::isnan(t_within) && !std::isnan(cost) && cost <= 1.05 * optimum) t_within = t;
        while (next < 3 && t >= checkpoints[next]) cost_at[next++] = cost;
    }
    std::printf("%s seed %s: cost@0.1s %.4f cost@0.5s %.4f cost@2s %.4f within5%% %.3f s\n",
                which.c_str(), argv[3], cost_at[0], cost_at[1], cost_at[2], t_within);
    return 0;
}
