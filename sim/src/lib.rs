//! trp-sim: worlds, robot, sensors and demonstrators.
