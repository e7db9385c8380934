#pragma once
// kata as a library: the public entry points a program embedding the engine may use
// (docs/architecture.md, "Embedding kata"). Installed with the package
// (find_package(kata), target kata::engine); everything reachable from here is
// installed and stays source-compatible within a minor version. Other engine headers
// (the offline method, the readers of motion files) are not installed.
//
//  - the tables file kata train writes: read_tables / parse_tables (throw InputError
//    naming the file and the byte), validate_tables, encode_tables (the bytes; the
//    run time writes no file);
//  - the run-time method for one live frame: FrameStep (built once from the tables;
//    step() never allocates, throws, locks or blocks) and its PoseOutput;
//  - the loop that drives it at a fixed rate over the ports a program implements
//    (MocapSource, PoseSink, Clock, optionally Gpio): ControlLoop;
//  - the move detector (MoveDetector: a completed primitive or whole motion as a
//    MoveEvent with its quality, for games), run by StepProcessor;
//  - the wire formats of the links: the pose packet (encode/decode), the move-event
//    packet that follows it when a move completed, their COBS stream framing for
//    serial links and the decoder of that stream, the KMRK marker datagram.
#include "engine/core/frame.hpp"
#include "engine/io/input_error.hpp"
#include "engine/loop/control_loop.hpp"
#include "engine/ports/clock.hpp"
#include "engine/ports/gpio.hpp"
#include "engine/ports/mocap_source.hpp"
#include "engine/ports/pose_sink.hpp"
#include "engine/protocol/marker_datagram.hpp"
#include "engine/protocol/move_event_packet.hpp"
#include "engine/protocol/pose_packet.hpp"
#include "engine/protocol/pose_stream.hpp"
#include "engine/runtime/frame_step.hpp"
#include "engine/runtime/move_detector.hpp"
#include "engine/runtime/pose_output.hpp"
#include "engine/tables/tables.hpp"
