# skinaid skin layout. Positions and directions are in each chain link's URDF frame.
layout: "asibot5-exp1"
description: "Experiment 1 skin (Stoelen et al. 2016, sec. 4.2): 229 taxels, 50 GP2D120 + 18 TCND5000, 10 deg FOV"
produced_by: "skinaid skin generate --spec calib/skins/asibot5-exp1.spec.yaml --output calib/skins/asibot5-exp1.yaml"
date: "2026-12-17"
frames: "positions and directions in the frame of the chain link carrying the sensor"
units: {length: m, area: m^2, angle: deg}
robot: "../robots/asibot5.urdf"
tip_link: "tcp"
connectivity: {rule: all, max_distance: 0.25, max_angle_deg: 70}
links:
  - link: "link1"
    taxels:
      - {id: "link1_t0", position: [-0.05, 6.123234e-18, 0.0025], normal: [-1, 1.2246468e-16, 0], area: 0.00157079633}
      - {id: "link1_t1", position: [0.0368684439, 0.0337745147, 0.0075], normal: [0.737368878, 0.675490294, 0], area: 0.00157079633}
      - {id: "link1_t2", position: [-0.00437128624, -0.049808552, 0.0125], normal: [-0.0874257247, -0.996171041, 0], area: 0.00157079633}
    proximity:
      - {id: "link1_p0", type: "GP2D120", position: [0.05, 0, 0.06], direction: [1, 0, 0], fov_deg: 10, rays: 6}
      - {id: "link1_p1", type: "GP2D120", position: [0.025, 0.0433012702, 0.06], direction: [0.5, 0.866025404, 0], fov_deg: 10, rays: 6}
      - {id: "link1_p2", type: "GP2D120", position: [-0.025, 0.0433012702, 0.06], direction: [-0.5, 0.866025404, 0], fov_deg: 10, rays: 6}
    virtual:
      - {id: "link1_v0", position: [0.0498181804, 0.00426015246, 0.0525], direction: [1, 0, 0]}
      - {id: "link1_v1", position: [0.0359288792, 0.0347723401, 0.0641666667], direction: [0.707106781, 0.707106781, 0]}
      - {id: "link1_v2", position: [0.000111550018, 0.0499998756, 0.0625], direction: [6.123234e-17, 1, 0]}
  - link: "link2"
    taxels:
      - {id: "link2_t0", position: [-0.045, 5.5109106e-18, 0.00277777778], normal: [-1, 1.2246468e-16, 0], area: 0.00157079633}
      - {id: "link2_t1", position: [0.0331815995, 0.0303970632, 0.00833333333], normal: [0.737368878, 0.675490294, 0], area: 0.00157079633}
      - {id: "link2_t2", position: [-0.00393415761, -0.0448276968, 0.0138888889], normal: [-0.0874257247, -0.996171041, 0], area: 0.00157079633}
    proximity:
      - {id: "link2_p0", type: "GP2D120", position: [0.045, 0, 0.1], direction: [1, 0, 0], fov_deg: 10, rays: 6}
      - {id: "link2_p1", type: "GP2D120", position: [0.0318198052, 0.0318198052, 0.1], direction: [0.707106781, 0.707106781, 0], fov_deg: 10, rays: 6}
      - {id: "link2_p2", type: "GP2D120", position: [2.7554553e-18, 0.045, 0.1], direction: [6.123234e-17, 1, 0], fov_deg: 10, rays: 6}
    virtual:
      - {id: "link2_v0", position: [0.0449615724, 0.00185930218, 0.0972222222], direction: [1, 0, 0]}
      - {id: "link2_v1", position: [0.0449706945, 0.00162377167, 0.297222222], direction: [1, 0, 0]}
      - {id: "link2_v2", position: [0.0293325172, 0.0341262866, 0.112777778], direction: [0.707106781, 0.707106781, 0]}
  - link: "link3"
    taxels:
      - {id: "link3_t0", position: [-0.045, 5.5109106e-18, 0.00277777778], normal: [-1, 1.2246468e-16, 0], area: 0.00157079633}
      - {id: "link3_t1", position: [0.0331815995, 0.0303970632, 0.00833333333], normal: [0.737368878, 0.675490294, 0], area: 0.00157079633}
      - {id: "link3_t2", position: [-0.00393415761, -0.0448276968, 0.0138888889], normal: [-0.0874257247, -0.996171041, 0], area: 0.00157079633}
    proximity:
      - {id: "link3_p0", type: "GP2D120", position: [0.045, 0, 0.1], direction: [1, 0, 0], fov_deg: 10, rays: 6}
      - {id: "link3_p1", type: "GP2D120", position: [0.0318198052, 0.0318198052, 0.1], direction: [0.707106781, 0.707106781, 0], fov_deg: 10, rays: 6}
      - {id: "link3_p2", type: "GP2D120", position: [2.7554553e-18, 0.045, 0.1], direction: [6.123234e-17, 1, 0], fov_deg: 10, rays: 6}
    virtual:
      - {id: "link3_v0", position: [0.0449615724, 0.00185930218, 0.0972222222], direction: [1, 0, 0]}
      - {id: "link3_v1", position: [0.0449706945, 0.00162377167, 0.297222222], direction: [1, 0, 0]}
      - {id: "link3_v2", position: [0.0293325172, 0.0341262866, 0.112777778], direction: [0.707106781, 0.707106781, 0]}
  - link: "link4"
    taxels:
      - {id: "link4_t0", position: [-0.05, 6.123234e-18, 0.0025], normal: [-1, 1.2246468e-16, 0], area: 0.00157079633}
      - {id: "link4_t1", position: [0.0368684439, 0.0337745147, 0.0075], normal: [0.737368878, 0.675490294, 0], area: 0.00157079633}
      - {id: "link4_t2", position: [-0.00437128624, -0.049808552, 0.0125], normal: [-0.0874257247, -0.996171041, 0], area: 0.00157079633}
    proximity:
      - {id: "link4_p0", type: "GP2D120", position: [0.05, 0, 0.06], direction: [1, 0, 0], fov_deg: 10, rays: 6}
      - {id: "link4_p1", type: "GP2D120", position: [0.0353553391, 0.0353553391, 0.06], direction: [0.707106781, 0.707106781, 0], fov_deg: 10, rays: 6}
      - {id: "link4_p2", type: "GP2D120", position: [3.061617e-18, 0.05, 0.06], direction: [6.123234e-17, 1, 0], fov_deg: 10, rays: 6}
    virtual:
      - {id: "link4_v0", position: [0.0498181804, 0.00426015246, 0.0525], direction: [1, 0, 0]}
      - {id: "link4_v1", position: [0.0359288792, 0.0347723401, 0.0641666667], direction: [0.707106781, 0.707106781, 0]}
      - {id: "link4_v2", position: [0.000111550018, 0.0499998756, 0.0625], direction: [6.123234e-17, 1, 0]}
  - link: "link5"
    taxels:
      - {id: "link5_t0", position: [0.04, -0.056, 0.03], normal: [1, 0, 0], area: 0.00168}
      - {id: "link5_t1", position: [0.04, -0.028, 0.00708203932], normal: [1, 0, 0], area: 0.00168}
      - {id: "link5_t2", position: [0.04, 0, 0.0441640786], normal: [1, 0, 0], area: 0.00168}
    proximity:
      - {id: "link5_p0", type: "GP2D120", position: [0.04, -0.035, 0.03], direction: [1, 0, 0], fov_deg: 10, rays: 6}
      - {id: "link5_p1", type: "GP2D120", position: [0.04, 0.035, 0.03], direction: [1, 0, 0], fov_deg: 10, rays: 6}
      - {id: "link5_p2", type: "GP2D120", position: [-0.04, -0.035, 0.03], direction: [-1, 0, 0], fov_deg: 10, rays: 6}
    virtual:
      - {id: "link5_v0", position: [0.04, -2.77555756e-18, 0.0321640786], direction: [1, 0, 0]}
      - {id: "link5_v1", position: [-0.04, -2.77555756e-18, 0.0321640786], direction: [-1, 0, 0]}
      - {id: "link5_v2", position: [0, 0.07, 0.0270820393], direction: [0, 1, 0]}
