"""Commands whose output must not change when the code is reorganised.

Each case is the argument list of one ``vibtool`` invocation, run from the
repository root: ``{sample}`` is ``sample_data``, ``{real}`` the shared real logs,
``{out}`` a fresh folder for output files. ``scripts/make_golden.py`` records
stdout, stderr, the exit status and every file written under ``{out}`` in
``tests/golden/``; ``tests/test_golden.py`` runs the same commands and compares
byte for byte. Timings (``compare``) and figures (PNG metadata) are left out.
"""

from __future__ import annotations

CASES: dict[str, list[str]] = {
    "analyze_stiff_csv": ["analyze", "{sample}/stiff_interaction.csv", "--signal", "velocity",
                          "--format", "csv", "--extrema", "{out}/extrema.csv"],
    "analyze_stiff_table": ["analyze", "{sample}/stiff_interaction.csv", "--signal", "velocity",
                            "--format", "table"],
    "analyze_smooth_json": ["analyze", "{sample}/smooth_interaction.parquet", "--signal", "force",
                            "--preset", "iad", "--v-max", "25", "--format", "json"],
    "analyze_fail_above": ["analyze", "{sample}/stiff_interaction.csv", "--signal", "velocity",
                           "--fail-above", "34", "-o", "{out}/timeline.json"],
    "analyze_stream": ["analyze", "{sample}/stiff_interaction.csv", "--signal", "velocity",
                       "--stream"],
    "analyze_passivity": ["analyze", "{sample}/stiff_interaction.csv", "--observer", "passivity",
                          "--force-column", "force", "--velocity-column", "velocity"],
    "analyze_spectral": ["analyze", "{sample}/stiff_interaction.csv", "--observer", "spectral",
                         "--signal", "velocity", "--format", "table"],
    "analyze_panda_fz": ["analyze", "{real}/panda-comanip/symbol17_rec2.csv", "--signal", "Fz",
                         "--format", "table"],
    "analyze_panda_parquet": ["analyze", "{real}/panda-comanip/symbol17_rec5.parquet",
                              "--signal", "vz", "--format", "csv"],
    "analyze_tecnalia": ["analyze", "{real}/tecnalia-force/Trial_3.csv", "--signal",
                         "objectRightFx", "--format", "table"],
    "analyze_joint_state_bag": ["analyze", "{real}/plotjuggler/fake_joint_state.bag", "--signal",
                                "/fake_joints_state.velocity[1]", "--format", "csv"],
    "analyze_turtle_lz4": ["analyze", "{real}/rosbagjs/example-lz4.bag", "--signal",
                           "/turtle1/pose.x", "--format", "table", "--narrow-window", "0.05"],
    "analyze_odom_mcap": ["analyze", "{real}/evo/nav2_turtlebot.mcap", "--signal",
                          "/odom.twist.twist.linear.x", "--narrow-window", "0.08",
                          "--format", "table"],
    "analyze_odom_rate_error": ["analyze", "{real}/evo/nav2_turtlebot.mcap", "--signal",
                                "/odom.twist.twist.linear.x"],
    "analyze_plotjuggler_csv": ["analyze", "{real}/plotjuggler/fake_joints.csv", "--format",
                                "table"],
    "analyze_no_signal": ["analyze", "{real}/panda-comanip/symbol17_rec2.csv"],
    "analyze_bad_topic": ["analyze", "{real}/rosbags-rs/test_bag_sqlite3", "--signal", "/nope.x"],
    "topics_panda": ["topics", "{real}/panda-comanip/symbol17_rec2.csv", "--format", "json"],
    "topics_tecnalia": ["topics", "{real}/tecnalia-force/Trial_3.csv", "--format", "text"],
    "topics_mcap": ["topics", "{real}/evo/nav2_turtlebot.mcap", "--format", "json"],
    "topics_bag1": ["topics", "{real}/rosbagjs/example-lz4.bag", "--format", "text"],
    "topics_bag2_sqlite": ["topics", "{real}/rosbags-rs/test_bag_sqlite3", "--format", "json"],
    "topics_bag2_mcap": ["topics", "{real}/rosbag2/mcap/talker", "--format", "text"],
    "topics_plotjuggler_db3": ["topics", "{real}/plotjuggler/rosbag2_test", "--format", "json"],
    "tune_table1": ["tune", "--fl", "2", "--fh", "15", "--rate", "500"],
    "tune_table1_json": ["tune", "--fl", "0.7", "--fh", "21", "--format", "json"],
    "tune_survey": ["tune", "--from", "{sample}/stiff_interaction.csv", "--signal", "velocity"],
    "tune_from": ["tune", "--from", "{sample}/stiff_interaction.csv", "--signal", "velocity",
                  "--calm", "0:2.5", "--vibrating", "3:8", "-o", "{out}/tuned.toml"],
    "tune_from_fail": ["tune", "--from", "{sample}/smooth_interaction.csv", "--signal",
                       "velocity", "--calm", "0:2.5", "--vibrating", "3:8"],
    "simulate_check": ["simulate", "--plant", "slider", "--check", "--format", "json"],
    "simulate_iad_table": ["simulate", "--plant", "iad", "--scenario", "stiff-hold",
                           "--format", "table", "--duration", "4", "-o", "{out}/run.csv"],
    "simulate_section5": ["simulate", "--plant", "section5", "--strategy", "admittance",
                          "--v-min", "15", "--v-max", "25", "--eta-min", "0", "--format", "json",
                          "--duration", "10"],
    "usage_error": ["analyze", "{sample}/stiff_interaction.csv", "--format", "xml"],
    "help_top": ["--help"],
}
