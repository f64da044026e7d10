#pragma once
// Speed benchmarks; speed_main.cpp runs them in turn. Each prints its own figures.

// Parsing and writing sessions: native JSON (a synthetic ~50 MB session) and, when the shared
// data is present, the IPIN 2023 GetSensorData logs concatenated.
void run_parse_speed_bench();

// Reconstruction: IMU samples per second through the engine core on one core.
void run_engine_speed_bench();
