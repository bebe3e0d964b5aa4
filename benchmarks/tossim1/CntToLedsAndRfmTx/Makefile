# CntToLedsAndRfmTx: TinyOS 1.x's CntToLedsAndRfm with a pass-through logger (make pc).
COMPONENT=CntToLedsAndRfmTx
PFLAGS += -I%T/lib/Counters
include $(MAKERULES)
