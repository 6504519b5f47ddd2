#include "hal/can/can_frame.hpp"

#include <linux/can.h>
#include <linux/can/error.h>

namespace locopush::hal {

static_assert(kCanEffFlag == CAN_EFF_FLAG && kCanRtrFlag == CAN_RTR_FLAG &&
                  kCanErrFlag == CAN_ERR_FLAG && kCanSffMask == CAN_SFF_MASK &&
                  kCanEffMask == CAN_EFF_MASK,
              "CanFrame flag bits must be the kernel's");

bool decode_error_frame(const CanFrame& f, CanErrorReport& report) {
  if ((f.id & kCanErrFlag) == 0) return false;
  const std::uint32_t cls = f.id & CAN_ERR_MASK;
  // Details live in data[]; a short frame leaves them zero.
  std::uint8_t d[CAN_ERR_DLC] = {};
  for (int i = 0; i < CAN_ERR_DLC && i < f.dlc; ++i) d[i] = f.data[i];

  CanErrorReport r;
  r.bus_off = (cls & CAN_ERR_BUSOFF) != 0;
  r.restarted = (cls & CAN_ERR_RESTARTED) != 0;
  r.no_ack = (cls & CAN_ERR_ACK) != 0;
  r.tx_timeout = (cls & CAN_ERR_TX_TIMEOUT) != 0;
  r.transceiver = (cls & CAN_ERR_TRX) != 0;
  r.lost_arbitration = (cls & CAN_ERR_LOSTARB) != 0;
  r.protocol_violation = (cls & (CAN_ERR_PROT | CAN_ERR_BUSERROR)) != 0;
  if (cls & CAN_ERR_CRTL) {
    const std::uint8_t c = d[1];
    r.error_passive = (c & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0;
    r.error_warning = (c & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0;
    r.controller_overflow = (c & (CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_TX_OVERFLOW)) != 0;
    r.back_to_active = (c & CAN_ERR_CRTL_ACTIVE) != 0;
  }
  report = r;
  return true;
}

BusState next_bus_state(BusState before, const CanErrorReport& r) {
  if (r.bus_off) return BusState::BusOff;
  if (r.restarted || r.back_to_active) return BusState::Active;
  if (r.error_passive) return BusState::Passive;
  if (r.error_warning) return BusState::Warning;
  return before;  // protocol errors, lost arbitration, ... leave the state as it was
}

}  // namespace locopush::hal
