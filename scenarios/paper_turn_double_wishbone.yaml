# The paper's turn (Falcinelli and Inaudi, MODEL.md §6): reference car A (double wishbones)
# enters, holds and leaves a 150 m radius left-hand turn, steered by the paper's driver
# (proportional steering on the lateral error of the car's nose; the same gain for both
# cars), throttle held at 0.9, 3rd gear, clutch idle. It starts on the straight at the
# speed where available and required power meet in 3rd gear at that throttle.
#
# Why these numbers (the paper gives none): 3rd gear at 90 % throttle puts the car at
# about 30.6 m/s (110 km/h); the car slows to about 30.2 m/s in the turn, and on a
# 150 m radius that is 6.1 m/s^2 (0.62 g), a brisk but sub-limit turn (outer front tyre
# at about 65 % of its grip), where the paper's premise -- small deflections about
# equilibrium -- holds and the two cars should respond alike. 270 degrees of arc (23 s)
# leave about 13 s of steady turning after the driver settles; 300 m of exit straight
# show the recovery.
name: paper_turn_double_wishbone
description: "Paper's turn: 150 m radius, entered, held for 270 deg and left; 3rd gear, throttle 0.9"
vehicle: paper_double_wishbone
initial:
  x: 0.0
  y: 0.0
  yaw: 0.0
  gear: 3
  # solved when the scenario loads (vehicle_sim.core.equilibrium.straight_line_speed):
  # about 30.61 m/s, in the engine's rev-limiter band
  speed: {power_balance: {throttle: 0.9}}
road: {terrain: plane, friction: 1.0}
driver:
  type: paper
  throttle: 0.9
  gear: 3
  gain: 1.0          # rad of steering wheel per m of nose lateral error (both cars)
  preview: 25.0      # m, nose point ahead of the CG on the body x axis
  path:
    segments:
      - straight: 50.0
      - arc: {radius: 150.0, angle_deg: 270.0, direction: left}
      - straight: 300.0
duration: 36.0
mode: lockstep
rates: {physics: 1000, publish: 100, control: 100}
integrator: rk4
record:
  topics: [odom, tire_states, suspension_state, powertrain_state, imu, command, diagnostics]
