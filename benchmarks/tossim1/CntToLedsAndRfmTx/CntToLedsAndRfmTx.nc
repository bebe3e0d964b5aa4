// CntToLedsAndRfmLog with its logger also wired to MicaHighSpeedRadioM's two
// radio coordinators (as LinkProbe is): besides each accepted send and each
// IntMsg reception it prints each start of transmission and each start-symbol
// detection on DBG_USR1. The coordinators' default handlers are empty and the
// logger draws no random numbers, so the simulated behaviour is that of
// CntToLedsAndRfm (benchmarks/tossim1_isolated.py reads it).
includes IntMsg;

configuration CntToLedsAndRfmTx {
}
implementation {
  components Main, Counter, IntToLeds, IntToRfm, TimerC, CntLogM, GenericComm, MicaHighSpeedRadioM;

  Main.StdControl -> Counter.StdControl;
  Main.StdControl -> IntToLeds.StdControl;
  Main.StdControl -> IntToRfm.StdControl;
  Main.StdControl -> TimerC.StdControl;
  Main.StdControl -> CntLogM.StdControl;
  Counter.Timer -> TimerC.Timer[unique("Timer")];
  IntToLeds <- Counter.IntOutput;
  Counter.IntOutput -> CntLogM.Upper;
  CntLogM.Lower -> IntToRfm;
  CntLogM.ReceiveIntMsg -> GenericComm.ReceiveMsg[AM_INTMSG];
  CntLogM.SendCoordinator -> MicaHighSpeedRadioM.RadioSendCoordinator;
  CntLogM.ReceiveCoordinator -> MicaHighSpeedRadioM.RadioReceiveCoordinator;
}
