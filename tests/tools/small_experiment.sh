# Sourced by the sweep and Slurm tests: small_experiment FILE NAME SEED OPERATORS LOG_OPERATOR
# writes a small exp1-like configuration (two conditions, tasks 1 and 3, one training and one
# measured session of one repetition, no familiarization) with absolute paths under $root.
small_experiment() {
  local file=$1 name=$2 seed=$3 operators=$4 log_operator=$5 cal=$root/calib
  cat >"$file" <<YAML
name: $name
seed: $seed
scene: $root/scenes/fridge/scene.yaml
robot: $cal/robots/asibot5.yaml
layout: $cal/skins/asibot5-exp1.yaml
aid: $cal/aid/paper-exp1.yaml
sensors: $cal/sensors
population: $cal/operators/population.yaml
operators: $operators
conditions: [none, learned]
tasks: [1, 3]
familiarization: {sessions: 0, repetitions: 0}
training: {sessions: 1, repetitions: 1}
measured: {sessions: 1, repetitions: 1}
delay: {mean: 0.3, sd: 0.03}
trial: {timeout: 60, control_rate: 100, sensor_rate: 50, rest_q: [0, -0.84, 2.5, -0.09, 0]}
logs: {operator: $log_operator}
YAML
}
