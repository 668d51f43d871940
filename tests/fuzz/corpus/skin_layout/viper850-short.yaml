# skinaid skin layout. Positions and directions are in each chain link's URDF frame.
layout: "viper850"
description: "Viper850 skin: taxels at 50 mm spacing, 36 Si1143 (30 deg FOV) on the upper arm, forearm and flange"
produced_by: "skinaid skin generate --spec calib/skins/viper850.spec.yaml --output calib/skins/viper850.yaml"
date: "2026-12-14"
frames: "positions and directions in the frame of the chain link carrying the sensor"
units: {length: m, area: m^2, angle: deg}
robot: "../robots/viper850.urdf"
tip_link: "flange"
connectivity: {rule: either, max_distance: 0.25, max_angle_deg: 70}
links:
  - link: "link2"
    taxels:
      - {id: "link2_t0", position: [0.0028515625, 8.57252759e-18, 0.16], normal: [-2.22044605e-16, 1.2246468e-16, 1], area: 0.00250836538}
      - {id: "link2_t1", position: [0.0085546875, 0.0472843206, 0.0383841785], normal: [1.63728781e-16, 0.675490294, -0.737368878], area: 0.00250836538}
      - {id: "link2_t2", position: [0.0142578125, -0.0697319729, 0.0961198007], normal: [-1.94124105e-17, -0.996171041, 0.0874257247], area: 0.00250836538}
    proximity:
      - {id: "link2_p0", type: "Si1143", position: [0.1095, 0, 0.02], direction: [2.22044605e-16, 0, -1], fov_deg: 30, rays: 6}
      - {id: "link2_p1", type: "Si1143", position: [0.1095, 0.0606217783, 0.055], direction: [1.11022302e-16, 0.866025404, -0.5], fov_deg: 30, rays: 6}
      - {id: "link2_p2", type: "Si1143", position: [0.1095, 0.0606217783, 0.125], direction: [-1.11022302e-16, 0.866025404, 0.5], fov_deg: 30, rays: 6}
    virtual:
      - {id: "link2_v0", position: [0.1095, 0, 0.02], direction: [2.22044605e-16, 0, -1]}
      - {id: "link2_v1", position: [0.1095, 0.0606217783, 0.055], direction: [1.11022302e-16, 0.866025404, -0.5]}
      - {id: "link2_v2", position: [0.1095, 0.0606217783, 0.125], direction: [-1.11022302e-16, 0.866025404, 0.5]}
  - link: "link4"
    taxels:
      - {id: "link4_t0", position: [-0.055, 6.7355574e-18, -0.346341463], normal: [-1, 1.2246468e-16, 0], area: 0.00252859897}
      - {id: "link4_t1", position: [0.0405552883, 0.0371519662, -0.33902439], normal: [0.737368878, 0.675490294, 0], area: 0.00252859897}
      - {id: "link4_t2", position: [-0.00480841486, -0.0547894072, -0.331707317], normal: [-0.0874257247, -0.996171041, 0], area: 0.00252859897}
    proximity:
      - {id: "link4_p0", type: "Si1143", position: [0.055, 0, -0.26], direction: [1, 0, 0], fov_deg: 30, rays: 6}
      - {id: "link4_p1", type: "Si1143", position: [0.0275, 0.0476313972, -0.26], direction: [0.5, 0.866025404, 0], fov_deg: 30, rays: 6}
      - {id: "link4_p2", type: "Si1143", position: [-0.0275, 0.0476313972, -0.26], direction: [-0.5, 0.866025404, 0], fov_deg: 30, rays: 6}
    virtual:
      - {id: "link4_v0", position: [0.055, 0, -0.26], direction: [1, 0, 0]}
      - {id: "link4_v1", position: [0.0275, 0.0476313972, -0.26], direction: [0.5, 0.866025404, 0]}
      - {id: "link4_v2", position: [-0.0275, 0.0476313972, -0.26], direction: [-0.5, 0.866025404, 0]}
  - link: "link6"
    taxels:
      - {id: "link6_t0", position: [-0.04, 4.8985872e-18, 0.065], normal: [-1, 1.2246468e-16, 0], area: 0.00251327412}
      - {id: "link6_t1", position: [0.0294947551, 0.0270196118, 0.075], normal: [0.737368878, 0.675490294, 0], area: 0.00251327412}
      - {id: "link6_t2", position: [-0.00349702899, -0.0398468416, 0.085], normal: [-0.0874257247, -0.996171041, 0], area: 0.00251327412}
    proximity:
      - {id: "link6_p0", type: "Si1143", position: [0.04, 0, 0.096], direction: [1, 0, 0], fov_deg: 30, rays: 6}
      - {id: "link6_p1", type: "Si1143", position: [0.02, 0.0346410162, 0.096], direction: [0.5, 0.866025404, 0], fov_deg: 30, rays: 6}
      - {id: "link6_p2", type: "Si1143", position: [-0.02, 0.0346410162, 0.096], direction: [-0.5, 0.866025404, 0], fov_deg: 30, rays: 6}
    virtual:
      - {id: "link6_v0", position: [0.04, 0, 0.096], direction: [1, 0, 0]}
      - {id: "link6_v1", position: [0.02, 0.0346410162, 0.096], direction: [0.5, 0.866025404, 0]}
      - {id: "link6_v2", position: [-0.02, 0.0346410162, 0.096], direction: [-0.5, 0.866025404, 0]}
