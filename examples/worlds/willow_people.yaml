# The real Willow Garage office map (shared data) with two people in its main corridor.
name: willow_people
map: ../../../shared/data/maps/willow-full.yaml
movers:
  - {name: visitor, radius: 0.25, speed: 0.4, random_walk: {min: [10, 20], max: [40, 22]}}
