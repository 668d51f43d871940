format: skinaid-weights
version: 1
scenario: "fridge"
layout: "asibot5-exp1"
layout_hash: "0123456789abcdef"
robot: "asibot5"
date: "2026-12-20"
produced_by: "fuzz seed"
learning: {gamma: 0.5, eta: 0.1, epsilon: 0.001, reference_dt: 0.02}
links:
  - link: "link1"
    virtual: ["link1_t0", "link1_t1"]
    proximity: ["link1_p0", "link1_p1", "link1_p2"]
    weights:
      - [0, 0, 0.25]
      - [1, 2, 1.5]
  - link: "link2"
    virtual: []
    proximity: ["link2_p0"]
    weights: []
