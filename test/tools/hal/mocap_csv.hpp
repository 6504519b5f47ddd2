// The mocap tools' CSV: sysid,compid,seq,time_usec,qw,qx,qy,qz,x,y,z (values as on the wire:
// NED, the sender's clock). mocap_decode writes it, mocap_send reads it.
#pragma once

#include "hal/mocap/mavlink.hpp"

#include <string>
#include <string_view>

namespace locopush::tools {

constexpr const char* kMocapCsvHeader = "sysid,compid,seq,time_usec,qw,qx,qy,qz,x,y,z";

/// Floats with nine significant digits: they read back to the same float.
std::string format_mocap_csv(const hal::AttPosMocap& m);

/// False for the header, blank lines, '#' comments and malformed rows.
bool parse_mocap_csv(std::string_view line, hal::AttPosMocap& out);

}  // namespace locopush::tools
