#pragma once
// One function per cogstereo command; each parses its own options (cli/args.hpp).
#include "cli/args.hpp"
#include "cogstereo/context.hpp"
#include "cogstereo/executor.hpp"

namespace cogstereo::cli {

int benchCommand(int argc, char** argv);
int conformanceCommand(int argc, char** argv);
int demoCommand(int argc, char** argv);
int devicesCommand(int argc, char** argv);
int evalCommand(int argc, char** argv);
int graphDemoCommand(int argc, char** argv);
int monoCommand(int argc, char** argv);
int stereoCommand(int argc, char** argv);

// --device and --validation, shared by every command that opens a device.
void addDeviceOptions(Args& args);
ContextOptions contextOptions(const Args& args);
// --precision fp32|fp16 (CompileOptions::precision) and --fp16-arithmetic on|off
// (CompileOptions::fp16Arithmetic), for every command that compiles a network.
void addPrecisionOption(Args& args);
Precision precisionOption(const Args& args);
std::optional<bool> fp16ArithmeticOption(const Args& args);

}  // namespace cogstereo::cli
