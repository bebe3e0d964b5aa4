"""Insert CntInstr's DBG_USR2 prints into the copied platform files (build_instr.sh)."""


def patch(path, pairs):
    s = open(path).read()
    for old, new in pairs:
        assert old in s, (path, old)
        s = s.replace(old, new, 1)
    open(path, "w").write(s)


patch("SpiByteFifoC.nc", [
    ("  uint8_t radioState;\n", "  uint8_t radioState;\n  uint8_t l100_onair;\n"),
    ("    else if (data->valid) {\n      tos_state.rfm->stop_transmit(NODE_NUM);\n",
     "    else if (data->valid) {\n      tos_state.rfm->stop_transmit(NODE_NUM);\n"
     "      if (radioState == RADIO_SENDING) {\n"
     "        if (!l100_onair) { l100_onair = 1; dbg(DBG_USR2, \"I X1 t=%lld\\n\", tos_state.tos_time); }\n"
     "      } else if (l100_onair) { l100_onair = 0; dbg(DBG_USR2, \"I X0 t=%lld\\n\", tos_state.tos_time); }\n"),
    ("    if (data->ending) {\n      spiByteEvents[NODE_NUM] = NULL;\n      tos_state.rfm->stop_transmit(NODE_NUM);\n",
     "    if (data->ending) {\n      spiByteEvents[NODE_NUM] = NULL;\n      tos_state.rfm->stop_transmit(NODE_NUM);\n"
     "      if (l100_onair) { l100_onair = 0; dbg(DBG_USR2, \"I X0 t=%lld\\n\", tos_state.tos_time); }\n"),
])
patch("MicaHighSpeedRadioM.nc", [
    ("\tif(calc_crc == rec_ptr->crc){",
     "\tdbg(DBG_USR2, \"I CRC ok=%d len=%d addr=%d type=%d d2=%d d3=%d t=%lld\\n\", (int)(calc_crc == rec_ptr->crc), "
     "(int)(unsigned char)rec_ptr->length, (int)rec_ptr->addr, (int)(unsigned char)rec_ptr->type, "
     "(int)(unsigned char)rec_ptr->data[2], (int)(unsigned char)rec_ptr->data[3], tos_state.tos_time);\n"
     "\tif(calc_crc == rec_ptr->crc){"),
    ("\tstate = RX_DONE_STATE;", "\tstate = RX_DONE_STATE;\n\tdbg(DBG_USR2, \"I RXD t=%lld\\n\", tos_state.tos_time);"),
])
patch("ChannelMonC.nc", [
    ("\tCM_state = START_SYMBOL_SEARCH;", "\tdbg(DBG_USR2, \"I PRE t=%lld\\n\", tos_state.tos_time);\n\tCM_state = START_SYMBOL_SEARCH;"),
    ("      if (CM_startSymBits == 0){\n\tCM_state = IDLE_STATE;",
     "      if (CM_startSymBits == 0){\n\tdbg(DBG_USR2, \"I PREX t=%lld\\n\", tos_state.tos_time);\n\tCM_state = IDLE_STATE;"),
    ("    //Reset to idle state.\n    CM_state = IDLE_STATE;",
     "    //Reset to idle state.\n    dbg(DBG_USR2, \"I CMS t=%lld\\n\", tos_state.tos_time);\n    CM_state = IDLE_STATE;"),
    ("  command result_t ChannelMon.macDelay() {",
     "  command result_t ChannelMon.macDelay() {\n    dbg(DBG_USR2, \"I MD st=%d t=%lld\\n\", (int)CM_state, tos_state.tos_time);"),
])
