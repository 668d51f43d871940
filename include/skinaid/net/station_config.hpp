#pragma once
//! \file station_config.hpp
//! Configuration files of the two stations (calib/stations/robot-sim.yaml, operator.yaml).
//! Paths inside a file are relative to that file. Loaders collect every problem and throw one
//! skinaid::ConfigError with `file:line: ...` entries; unknown keys are errors (typos).
//!
//! Common section:
//!   dds:
//!     domain: 0                   # DDS domain id 0..230
//!     config: cyclone-loopback.xml  # Cyclone XML (loopback or two-machine), relative path
//!     partition: ""               # optional DDS partition (sessions, tests)
//!   security:                     # optional: DDS Security (skinaid security init DIR)
//!     enabled: false
//!     dir: keystore               # the keystore written by `skinaid security init`
//!     insecure: false             # robot: true = run without security beyond loopback
//!
//! The robot station refuses a file whose Cyclone configuration reaches beyond this host
//! (cyclone_network_reach()) with security off, unless `insecure: true` says that is meant;
//! then it prints `robot: warning insecure ...` at start and every kInsecureWarningPeriod.

#include <cstdint>
#include <string>
#include <vector>

#include "skinaid/aid/params.hpp"
#include "skinaid/core/diagnostics.hpp"
#include "skinaid/hw/input_device.hpp"
#include "skinaid/net/command_validity.hpp"

namespace skinaid::net {

struct DdsParams {
  int domain = 0;            //!< DDS domain id, 0..230
  std::string config;        //!< Cyclone XML file (absolute after loading); "" = CYCLONEDDS_URI
  std::string partition;     //!< DDS partition ("" = default partition)
  bool security = false;     //!< DDS Security on
  std::string security_dir;  //!< keystore directory (absolute after loading)
  bool insecure = false;     //!< security.insecure: security off beyond loopback on purpose
  //! Robot station: why its Cyclone configuration reaches beyond loopback ("" = loopback
  //! only), filled by load_robot_station_params() (cyclone_network_reach()).
  std::string non_loopback;
  SourceLoc loc;  //!< where the section was read
  //! Security off on a network beyond loopback (accepted only with insecure: true).
  bool insecure_network() const noexcept { return !security && !non_loopback.empty(); }
};

//! Period of the robot station's `robot: warning insecure` line [s].
inline constexpr double kInsecureWarningPeriod = 10.0;

//! Where a Cyclone DDS configuration lets the station talk to other hosts.
struct NetworkReach {
  std::string reason;  //!< what reaches beyond loopback ("" = loopback only)
  SourceLoc loc;       //!< the element that says so (file:line), or the file
  bool loopback() const noexcept { return reason.empty(); }
};

//! Reads Cyclone XML `xml` (from `file`, for the locations) and says whether it stays on
//! loopback: every <Domain> must name its interfaces (<NetworkInterface name="lo"> or an
//! address 127.x.x.x / ::1, or the older <NetworkInterfaceAddress>), none autodetermined, set
//! <AllowMulticast>false</AllowMulticast> (Cyclone's default allows multicast), and list only
//! loopback <Peer> addresses (127.x.x.x, localhost, ::1). An empty `xml` is Cyclone's default
//! configuration (every interface, multicast): not loopback. Comments are ignored.
NetworkReach cyclone_network_reach(const std::string& xml, const std::string& file);

//! The Cyclone configuration string for a station: the XML file's text, with the station's
//! `<Security>` element (security.hpp) inserted into its `<Domain>` when security is on.
//! `role` is "robot" or "operator". Throws ConfigError naming the file (unreadable, no
//! <Domain>, bad credentials when security is on).
std::string participant_config(const DdsParams& dds, const std::string& role);

//! The robot station's skin backend, `skin:` in the station file. Either the scalar
//! `simulated` (the simulated skin in the scene) or a map:
//!   skin:
//!     source: boards            # simulated | boards | emulated-boards | si1143 | si1143-emulated
//!     serial: /dev/ttyUSB0      # boards: the link boards' serial port (or an emulator's pty)
//!     baud: 115200              # boards: line rate [bit/s]
//!     map: ../hw/asibot5-exp2-boards.yaml  # boards, emulated-boards, si1143*: hardware-skin file
//!                               # (si1143*: with the `si1143:` bus section,
//!                               ../hw/viper850-si1143.yaml)
//!     i2c: /dev/i2c-1           # si1143: the I2C adapter
//!     reinit: enable_toggle     # enable_toggle (default) | never: see stations.hpp
//!     emulator_rate: 100        # emulated-boards: sample frames per board [Hz]
//!     emulator_seed: 1          # emulated-boards, si1143-emulated: seed of the emulated values
//! With a hardware skin the arm (arm::SimulatedArm or vpSimulatorViper850) is behind
//! arm::AidedRobot, whose skin source is hw::HardwareSkin (arm::HardwareSkinSource). si1143 runs
//! hw::Si1143 drivers on a Linux I2C adapter behind TCA9548A switches (hw::LinuxI2cBus,
//! hw::I2cMux), si1143-emulated the same drivers on the register-level emulated bench
//! (hw::EmulatedI2cBus, Tca9548aEmulator, Si1143Emulator) whose chips see the simulated scene;
//! both feed proximity signals only (taxels read 0).
struct SkinBackendParams {
  std::string source = "simulated";  //!< simulated | boards | emulated-boards | si1143[-emulated]
  std::string serial;                //!< boards: serial device path
  int baud = 115200;                 //!< boards: line rate [bit/s]
  std::string map;                   //!< hardware-skin file (absolute after loading)
  std::string i2c;                   //!< si1143: I2C adapter path (/dev/i2c-N)
  bool reinit_on_enable = true;      //!< reinit: enable_toggle (true) | never (false)
  double emulator_rate = 100.0;      //!< emulated-boards: frames per second per board [Hz]
  std::uint64_t emulator_seed = 1;   //!< emulated-boards: value seed
  SourceLoc loc;                     //!< where `skin` was read
  bool hardware() const noexcept { return source != "simulated"; }
};

//! The robot station's depth source, `depth:` in the station file: the scalar `none`, or
//!   depth:
//!     source: simulated            # none | simulated | kinect
//!     camera: ../cameras/kinect-v1.yaml  # depth camera model (perception/camera.hpp)
//!     scene_camera: behind_user    # where it is: a camera of the scene file (its pose wMc)
//!     fov_deg: 30                  # field of view of the aid's depth inputs [deg]
//!                                  # (skin::with_depth_inputs, one per IR / virtual sensor pose)
//!     rate: 0                      # map updates in the control loop [Hz]; 0: one map at start
//!                                  # (simulated only; kinect maps every frame it receives)
//!     decimate: 2                  # frames read out at 1/n resolution (mapped and published)
//!     resolution: 0.02             # map voxel edge [m]
//!     leaf: 0.01                   # voxel-grid filter leaf [m]
//!     padding: 0.02                # robot self-filter padding [m]
//!     noise: true                  # camera noise and material dropouts (simulated only)
//!     publish_rate: 2              # PointCloud2 + CompressedImage published [Hz]; 0: none
//!     max_points: 5000             # points per published cloud (even down-sampling)
//!     jpeg_quality: 80             # 1..100
//!     device: 0                    # kinect: libfreenect device index
//!     fakenect: recording/         # kinect: replay this fakenect recording (FAKENECT_PATH;
//!                                  # the process must load fakenect's libfreenect.so)
//!     max_age: 0.5                 # kinect: depth inputs from a frame older than this [s]
//!                                  # read "unknown" (the response model's far value), 0.01..10
//!     required: false              # kinect: true = no fresh depth stops the arm (the skin
//!                                  # read fails: kNotReady before the first frame, kStale after)
//! `simulated` is the experiment's fused condition: the simulated Kinect in the scene feeds the
//! depth pipeline (perception::DepthMapper) whose distances are extra proximity inputs of the
//! aid (use an aid file fitted for them, e.g. calib/aid/fused-exp1.yaml). Needs arm: simulated
//! and skin: simulated in this build.
//! `kinect` reads a Kinect v1 through libfreenect (hw::KinectDriver, 11-bit raw depth) on its own
//! thread: every frame goes through the same pipeline (the robot self-filtered at the latest
//! joint positions) and the depth inputs are handed to the control loop; frames are published
//! as with `simulated`. The camera's pose is the scene camera `scene_camera` (the camera file
//! holds intrinsics only). Needs skin: simulated (any arm backend). The depth inputs age with
//! their frame: older than max_age (the stream ended, the device stalled or was unplugged) they
//! read unknown, so the aid never acts on a stale map; with required: true the arm also stops
//! (arm::AidedRobot sends zero joint velocity while the skin read fails).
struct DepthBackendParams {
  std::string source = "none";               //!< none | simulated | kinect
  std::string camera;                        //!< camera model file (absolute after loading)
  std::string scene_camera = "behind_user";  //!< scene camera name
  double fov_deg = 30.0;                     //!< depth inputs' full field of view [deg]
  double rate = 0.0;                         //!< map updates in the control loop [Hz]
  int decimate = 2;                          //!< read-out decimation [1], >= 1
  double resolution = 0.02;                  //!< map voxel edge [m]
  double leaf = 0.01;                        //!< voxel-grid leaf [m]
  double padding = 0.02;                     //!< self-filter padding [m]
  bool noise = true;                         //!< camera noise
  double publish_rate = 2.0;                 //!< points + image [Hz], 0 = not published
  int max_points = 5000;                     //!< points per cloud [1], >= 1
  int jpeg_quality = 80;                     //!< JPEG quality 1..100
  int device = 0;                            //!< kinect: libfreenect device index, >= 0
  std::string fakenect;                      //!< kinect: recording dir (absolute), "" = device
  double max_age = 0.5;                      //!< kinect: depth input age limit [s], 0.01..10
  bool required = false;                     //!< kinect: stale/absent depth stops the arm
  SourceLoc loc;                             //!< where `depth` was read
  bool enabled() const noexcept { return source != "none"; }
};

//! calib/stations/robot-sim.yaml
struct RobotStationParams {
  DdsParams dds;
  //! Arm backend: "simulated" (the kinematic arm of sim::Simulation, or arm::SimulatedArm with a
  //! hardware skin) or "viper850-sim" (ViSP's vpSimulatorViper850, headless, behind
  //! arm::AidedRobot; robot: must be the 6-joint Viper 850 configuration).
  std::string arm = "simulated";
  std::string skin = "simulated";    //!< skin source (= skin_backend.source)
  SkinBackendParams skin_backend;    //!< `skin:` (see SkinBackendParams)
  std::string depth = "none";        //!< depth source (= depth_backend.source)
  DepthBackendParams depth_backend;  //!< `depth:` (see DepthBackendParams)
  std::string robot;                 //!< robot configuration (calib/robots/*.yaml)
  std::string layout;                //!< skin layout
  std::string scene;                 //!< scene file (scenes/fridge/scene.yaml)
  std::string aid;                   //!< aid parameters
  std::string sensors;               //!< sensor response directory ("" = next to calib)
  std::string weights;               //!< optional weight set
  std::vector<double> q0;            //!< initial joint positions [rad] (empty: zeros)
  double control_rate = 200.0;       //!< control ticks [Hz], 10..2000
  double sensor_rate = 50.0;         //!< proximity sensors [Hz], <= control_rate
  double feedback_rate = 50.0;  //!< joint states + aid feedback published [Hz], <= control_rate
  double skin_rate = 10.0;      //!< skin readings published [Hz], <= feedback_rate
  double log_rate = 50.0;       //!< run-log rows [Hz], <= control_rate
  double sync_rate = 4.0;       //!< clock-sync requests [Hz], > 0
  double duration = 0.0;        //!< stop after this long [s]; 0 = until SIGINT/SIGTERM
  std::uint64_t seed = 1;       //!< sensor noise seed
  bool noise = true;            //!< simulated sensor noise
  //! Print one event line per executed command (benchmarks): `robot: exec seq=N latency=L
  //! raw=R`, L = time at the arm - (send time + clock offset), R = time at the arm - send time
  //! [s].
  bool trace_commands = false;
  //! Consecutive control-loop overruns (a tick starting more than one period late) that stop
  //! the arm as a fault [ticks], >= 1
  int max_overruns = 10;
  //! The watchdog thread zeroes the arm backend's velocity when the control loop has not ticked
  //! for this long [s], in [0.001, 10]
  double watchdog_timeout = 0.1;
  std::string log;                 //!< run log path ("" = none)
  CommandValidityParams validity;  //!< `command_validity:` (command_validity.hpp)
  //! `ssm:` the speed-and-separation envelope after the learned limiter (aid/ssm.hpp), on by
  //! default in the station (keys enabled, latency [s], stop_deceleration [m/s^2],
  //! uncertainty [m], contact; the sensor and loop periods are the station's). It replaces the
  //! aid file's ssm section.
  aid::SsmParams ssm = [] {
    aid::SsmParams s;
    s.enabled = true;
    return s;
  }();
};

//! calib/stations/operator.yaml
struct OperatorStationParams {
  DdsParams dds;
  std::string device = "scripted";  //!< scripted | keyboard | evdev | spacemouse
  std::string script;               //!< scripted: input CSV (hw::load_input_csv format)
  std::string evdev;                //!< evdev: /dev/input/eventN
  double end_hold = 0.0;            //!< scripted: hold the last row this long [s]
  //! Record the device's samples to this input CSV ("" = off); replay it with
  //! `device: scripted, script: <file>` (hw::RecordingInput, hw::ScriptedInput).
  std::string record;
  std::string aid;              //!< aid parameters (feedback gains for the haptic force)
  hw::HybridParams hybrid;      //!< `hybrid:` (input_device.hpp)
  double rate = 50.0;           //!< command rate [Hz], 1..1000
  double ttl = 0.25;            //!< time-to-live of each command [s], > 0
  std::string frame_id = "ee";  //!< header.frame_id of the commands
  bool wait_for_robot = true;   //!< start the script when the robot is matched
  double robot_timeout = 30.0;  //!< give up waiting for the robot after [s]
  double duration = 0.0;        //!< stop after [s]; 0 = until the script ends / SIGINT
  bool status_line = true;      //!< one-line terminal status (stderr)
  std::string log;              //!< operator log path ("" = none)
  //! `audio:` the aid's audio cue (aid::AudioCue with the aid file's `audio` parameters) driven
  //! by the feedback's r_max (beeps when > r_on) and collision count (a pulse per new
  //! collision). Off by default. `audio: {device: default}` plays through ALSA
  //! (hw::AlsaAudioOut); `audio: {wav: out.wav, max_seconds: 600}` renders on the station
  //! clock into a WAV file (hw::WavAudioOut) written when the station stops.
  std::string audio_device;          //!< ALSA PCM name ("" = no ALSA output)
  std::string audio_wav;             //!< WAV path ("" = none; absolute after loading)
  double audio_max_seconds = 600.0;  //!< WAV capacity [s], > 0
};

//! Load a robot station file. Throws ConfigError (every problem, file:line).
RobotStationParams load_robot_station_params(const std::string& path);
//! Load an operator station file. Throws ConfigError (every problem, file:line).
OperatorStationParams load_operator_station_params(const std::string& path);

}  // namespace skinaid::net
