// Pass-through logger of CntToLedsAndRfmLog. Lines on DBG_USR1:
//   CL BOOT t=T
//   CL SEND src=S val=V t=T      (IntToRfm accepted the value: one frame)
//   CL RECV src=S dst=D val=V t=T
//   CL TXSTART t=T               (the MAC found the channel idle: the start symbol goes out)
//   CL RXSTART t=T               (a start symbol was detected)
// T is the simulation time in 4 MHz ticks.
includes IntMsg;

module CntLogM {
  provides {
    interface StdControl;
    interface IntOutput as Upper;
  }
  uses {
    interface IntOutput as Lower;
    interface ReceiveMsg as ReceiveIntMsg;
    interface RadioCoordinator as SendCoordinator;
    interface RadioCoordinator as ReceiveCoordinator;
  }
}
implementation {
  command result_t StdControl.init() {
    return SUCCESS;
  }

  command result_t StdControl.start() {
    dbg(DBG_USR1, "CL BOOT t=%lld\n", tos_state.tos_time);
    return SUCCESS;
  }

  command result_t StdControl.stop() {
    return SUCCESS;
  }

  command result_t Upper.output(uint16_t value) {
    result_t ok = call Lower.output(value);
    if (ok) {
      dbg(DBG_USR1, "CL SEND src=%d val=%d t=%lld\n", (int)TOS_LOCAL_ADDRESS, (int)value,
          tos_state.tos_time);
    }
    return ok;
  }

  event result_t Lower.outputComplete(result_t success) {
    return signal Upper.outputComplete(success);
  }

  event TOS_MsgPtr ReceiveIntMsg.receive(TOS_MsgPtr got) {
    IntMsg* m = (IntMsg*)got->data;
    dbg(DBG_USR1, "CL RECV src=%d dst=%d val=%d t=%lld\n", (int)m->src, (int)TOS_LOCAL_ADDRESS,
        (int)m->val, tos_state.tos_time);
    return got;
  }

  async event void SendCoordinator.startSymbol(uint8_t bitsPerBlock, uint8_t offset, TOS_MsgPtr buf) {
    dbg(DBG_USR1, "CL TXSTART t=%lld\n", tos_state.tos_time);
  }

  async event void SendCoordinator.byte(TOS_MsgPtr buf, uint8_t byteCount) {
  }

  async event void ReceiveCoordinator.startSymbol(uint8_t bitsPerBlock, uint8_t offset, TOS_MsgPtr buf) {
    dbg(DBG_USR1, "CL RXSTART t=%lld\n", tos_state.tos_time);
  }

  async event void ReceiveCoordinator.byte(TOS_MsgPtr buf, uint8_t byteCount) {
  }

  async event void SendCoordinator.blockTimer() {
  }

  async event void ReceiveCoordinator.blockTimer() {
  }
}
