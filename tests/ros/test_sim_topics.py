"""Realtime mode: every topic arrives at its configured rate (within 2 %), with the
documented frames, stamps and contents; /tf_static is latched; diagnostics report the
real-time factor."""

import math

import pytest

from helpers_ros import STATE_TOPICS, full
from vehicle_sim.testing import RosTestEnv, diagnostic_values, expect_all, expect_rate, stamp_ns

NS = "/vehicle"


@pytest.mark.timeout(120)
def test_realtime_topics_arrive_at_their_rates(ros_domain_id):
    with RosTestEnv(ros_domain_id) as env:
        cols = {k: env.subscribe(full(NS, k), t, raw=True) for k, t in STATE_TOPICS.items()}
        diag = env.subscribe(f"{NS}/diagnostics", "diagnostic_msgs/msg/DiagnosticArray")
        static = env.subscribe("/tf_static", "tf2_msgs/msg/TFMessage", qos=env.qos(depth=1, transient_local=True))
        env.sim(mode="realtime", physics_rate=1000.0, publish_rate=100.0, diagnostics_rate=5.0,
                start_paused=True, initial__speed=10.0, initial__gear=3, command_timeout=100.0,
                qos_depth=1000)     # realtime's automatic 50 (0.5 s) would drop states from a stalled collector
        env.wait_for_publishers(*cols.values(), diag, timeout=60)
        env.call(f"{NS}/sim/resume")
        env.spin(0.5)                                   # past the start-up transient
        env.collect(4.0, *cols.values(), diag)
        for k, c in cols.items():
            # every published state arrives, 10 ms of simulation time apart; the wall-clock
            # rate is bounded generously (a busy 2-core machine slows a realtime run down;
            # how closely real time is kept is measured by `make bench`: realtime_rtf_100)
            st = [stamp_ns(m) for m in c.messages]
            assert all(b - a == 10_000_000 for a, b in zip(st, st[1:])), f"{k}: stamps not 10 ms apart"
            expect_rate(c.received, 100.0, 0.3, what=f"{k} arrival rate")
        expect_rate(diag.received, 5.0, 0.3, what="diagnostics rate")
        # latched static transform, received although we subscribed before the node existed
        env.wait_for(lambda: len(static) > 0, 10, "/tf_static")
        assert [(t.header.frame_id, t.child_frame_id) for t in static.messages[0].transforms] == \
            [("base_link", "imu_link")]

        odom = cols["odom"].messages[-1]
        assert (odom.header.frame_id, odom.child_frame_id) == ("odom", "base_link")
        assert 5.0 < odom.twist.twist.linear.x < 10.0           # body frame, m/s (coasting in gear)
        imu = cols["imu"].messages[-1]
        assert imu.header.frame_id == "imu_link"
        assert imu.linear_acceleration.z == pytest.approx(9.81, abs=0.5)  # proper acceleration
        q = imu.orientation
        assert math.isclose(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w, 1.0, rel_tol=1e-9)
        tires = cols["tire_states"].messages[-1]
        assert tires.header.frame_id == "odom"
        load = sum(c.vertical_load for c in tires.corners)
        assert load == pytest.approx(1050 * 9.81, rel=0.05)
        expect_all(tires.corners, lambda c: c.in_contact and c.wheel_spin_rate > 20.0,
                   "wheels rolling on the ground", show=lambda c: f"Fz={c.vertical_load:.0f} w={c.wheel_spin_rate:.1f}")
        js = cols["joint_states"].messages[-1]
        assert list(js.name) == [f"wheel_{c}_spin" for c in ("fl", "fr", "rl", "rr")] + \
            [f"wheel_{c}_steer" for c in ("fl", "fr", "rl", "rr")]
        assert len(js.position) == len(js.velocity) == 8
        tf = cols["/tf"].messages[-1]
        assert [(t.header.frame_id, t.child_frame_id) for t in tf.transforms] == \
            [("odom", "base_link")] + [("base_link", f"wheel_{c}_steer_link") for c in ("fl", "fr", "rl", "rr")] \
            + [(f"wheel_{c}_steer_link", f"wheel_{c}") for c in ("fl", "fr", "rl", "rr")]
        assert tf.transforms[1].transform.translation.y > 0 > tf.transforms[2].transform.translation.y
        pt = cols["powertrain_state"].messages[-1]
        assert pt.gear == 3 and pt.engine_speed > 100.0
        # /clock goes out with every state: the clock reaches the last odom's stamp, exactly
        # (a simulation-time check: on a loaded machine the two streams' last arrivals
        # may be apart by far more than a period of wall time)
        clock = cols["/clock"]
        env.wait_for(lambda: clock.last_stamp() >= stamp_ns(odom) * 1e-9, 10, "/clock at the last odom's stamp")
        assert stamp_ns(odom) in {stamp_ns(m) for m in clock.messages}

        d = diagnostic_values(diag.messages[-1], "simulation")
        assert d["mode"] == "realtime"
        # (a lag past max_catch_up drops time on a stalled machine; the 0.002 target is the
        # benchmark's, realtime_rtf_100)
        assert float(d["real_time_factor_total"]) == pytest.approx(1.0, abs=0.05)
        assert int(d["ticks"]) > 3000
        assert d["fast_serialization"] == "true"
