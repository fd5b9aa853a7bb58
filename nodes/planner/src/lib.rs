//! Global planner: RRTx rooted at the goal, pedestrian-inflated edge costs, trapezoidal velocity profile.
