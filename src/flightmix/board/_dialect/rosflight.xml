<?xml version="1.0"?>
<!--
The MAVLink 1 dialect of the ROSflight firmware (rosflight_firmware e8cf6a0f, comms/mavlink),
as far as the board link of flightmix goes: every message the board sends or acts on, with the
firmware's message ids, field names, types and field order, so that pymavlink's generated code
computes the same CRC_EXTRA bytes as the board. Descriptions are ours and short; the enums are
only the ones flightmix uses.

rosflight.py next to this file is generated from it by pymavlink's mavgen (language Python3,
wire protocol 1.0; do not edit that file): python -m flightmix.board._dialect regenerates it.
tests/board/test_dialect.py checks that this gives the shipped file byte for byte.
-->
<mavlink>
  <enums>
    <enum name="ROSFLIGHT_CMD">
      <description>Command codes of ROSFLIGHT_CMD and ROSFLIGHT_CMD_ACK.</description>
      <entry value="0" name="ROSFLIGHT_CMD_RC_CALIBRATION"/>
      <entry value="1" name="ROSFLIGHT_CMD_ACCEL_CALIBRATION"/>
      <entry value="2" name="ROSFLIGHT_CMD_GYRO_CALIBRATION"/>
      <entry value="3" name="ROSFLIGHT_CMD_BARO_CALIBRATION"/>
      <entry value="4" name="ROSFLIGHT_CMD_AIRSPEED_CALIBRATION"/>
      <entry value="5" name="ROSFLIGHT_CMD_READ_PARAMS"/>
      <entry value="6" name="ROSFLIGHT_CMD_WRITE_PARAMS"/>
      <entry value="7" name="ROSFLIGHT_CMD_SET_PARAM_DEFAULTS"/>
      <entry value="8" name="ROSFLIGHT_CMD_REBOOT"/>
      <entry value="9" name="ROSFLIGHT_CMD_REBOOT_TO_BOOTLOADER"/>
      <entry value="10" name="ROSFLIGHT_CMD_SEND_VERSION"/>
      <entry value="11" name="ROSFLIGHT_CMD_RESET_ORIGIN"/>
      <entry value="12" name="ROSFLIGHT_CMD_SEND_ALL_CONFIG_INFOS"/>
    </enum>
    <enum name="ROSFLIGHT_CMD_RESPONSE">
      <description>The success field of ROSFLIGHT_CMD_ACK.</description>
      <entry value="0" name="ROSFLIGHT_CMD_FAILED"/>
      <entry value="1" name="ROSFLIGHT_CMD_SUCCESS"/>
    </enum>
    <enum name="MAV_PARAM_TYPE">
      <description>Parameter types; the board uses INT32 (bit-cast into param_value) and REAL32.</description>
      <entry value="6" name="MAV_PARAM_TYPE_INT32"/>
      <entry value="9" name="MAV_PARAM_TYPE_REAL32"/>
    </enum>
    <enum name="MAV_COMPONENT">
      <description>Component ids the board sends from.</description>
      <entry value="0" name="MAV_COMP_ID_ALL"/>
      <entry value="250" name="MAV_COMP_ID_ROSFLIGHT_FIRMWARE"/>
    </enum>
  </enums>
  <messages>
    <!-- The ROSflight-specific messages (ids 180-199). -->
    <message id="180" name="OFFBOARD_CONTROL">
      <description>Offboard setpoint (to the board).</description>
      <field type="uint8_t" name="mode">Control mode.</field>
      <field type="uint16_t" name="ignore">Bit mask of the u entries to ignore.</field>
      <field type="float[10]" name="u">Setpoints, meaning given by mode.</field>
    </message>
    <message id="181" name="SMALL_IMU">
      <description>IMU sample (telemetry).</description>
      <field type="uint64_t" name="time_boot_us">Sample time since boot (us).</field>
      <field type="float" name="xacc">Acceleration x (m/s^2).</field>
      <field type="float" name="yacc">Acceleration y (m/s^2).</field>
      <field type="float" name="zacc">Acceleration z (m/s^2).</field>
      <field type="float" name="xgyro">Rate about x (rad/s).</field>
      <field type="float" name="ygyro">Rate about y (rad/s).</field>
      <field type="float" name="zgyro">Rate about z (rad/s).</field>
      <field type="float" name="temperature">IMU temperature.</field>
    </message>
    <message id="182" name="SMALL_MAG">
      <description>Magnetometer sample (telemetry).</description>
      <field type="float" name="xmag">Field x.</field>
      <field type="float" name="ymag">Field y.</field>
      <field type="float" name="zmag">Field z.</field>
    </message>
    <message id="183" name="SMALL_BARO">
      <description>Barometer sample (telemetry).</description>
      <field type="float" name="altitude">Altitude (m).</field>
      <field type="float" name="pressure">Pressure (Pa).</field>
      <field type="float" name="temperature">Temperature (K).</field>
    </message>
    <message id="184" name="DIFF_PRESSURE">
      <description>Airspeed sensor sample (telemetry).</description>
      <field type="float" name="velocity">Airspeed (m/s).</field>
      <field type="float" name="diff_pressure">Differential pressure (Pa).</field>
      <field type="float" name="temperature">Temperature (K).</field>
    </message>
    <message id="187" name="SMALL_RANGE">
      <description>Range sensor sample (telemetry).</description>
      <field type="uint8_t" name="type">Sensor kind (0 sonar, 1 lidar).</field>
      <field type="float" name="range">Range (m).</field>
      <field type="float" name="max_range">Largest range (m).</field>
      <field type="float" name="min_range">Smallest range (m).</field>
    </message>
    <message id="188" name="ROSFLIGHT_CMD">
      <description>A command to the board.</description>
      <field type="uint8_t" name="command" enum="ROSFLIGHT_CMD">Command code.</field>
    </message>
    <message id="189" name="ROSFLIGHT_CMD_ACK">
      <description>The board's answer to ROSFLIGHT_CMD.</description>
      <field type="uint8_t" name="command" enum="ROSFLIGHT_CMD">Command code answered.</field>
      <field type="uint8_t" name="success" enum="ROSFLIGHT_CMD_RESPONSE">1 done, 0 failed.</field>
    </message>
    <message id="190" name="ROSFLIGHT_OUTPUT_RAW">
      <description>Mixer outputs (telemetry).</description>
      <field type="uint64_t" name="stamp">Time (us).</field>
      <field type="float[14]" name="values">Output values.</field>
    </message>
    <message id="191" name="ROSFLIGHT_STATUS">
      <description>Board state (telemetry, 10 Hz).</description>
      <field type="uint8_t" name="armed">1 when armed.</field>
      <field type="uint8_t" name="failsafe">1 in failsafe.</field>
      <field type="uint16_t" name="rc_override">RC override bits.</field>
      <field type="uint8_t" name="offboard">1 under offboard control.</field>
      <field type="uint8_t" name="error_code">Error bits.</field>
      <field type="uint8_t" name="control_mode">Control mode.</field>
      <field type="int16_t" name="num_errors">Error count.</field>
      <field type="int16_t" name="loop_time_us">Main loop time (us).</field>
    </message>
    <message id="192" name="ROSFLIGHT_VERSION">
      <description>Firmware version string.</description>
      <field type="char[50]" name="version">git describe of the firmware.</field>
    </message>
    <message id="193" name="ROSFLIGHT_AUX_CMD">
      <description>Auxiliary outputs (to the board).</description>
      <field type="uint8_t[14]" name="type_array">Output kinds.</field>
      <field type="float[14]" name="aux_cmd_array">Output values.</field>
    </message>
    <message id="195" name="EXTERNAL_ATTITUDE">
      <description>Attitude from an external source (to the board).</description>
      <field type="float" name="qw">Quaternion w.</field>
      <field type="float" name="qx">Quaternion x.</field>
      <field type="float" name="qy">Quaternion y.</field>
      <field type="float" name="qz">Quaternion z.</field>
    </message>
    <message id="196" name="ROSFLIGHT_HARD_ERROR">
      <description>Report of a hard fault before the last reset.</description>
      <field type="uint32_t" name="error_code">Fault code.</field>
      <field type="uint32_t" name="pc">Program counter.</field>
      <field type="uint32_t" name="reset_count">Resets so far.</field>
      <field type="uint32_t" name="doRearm">Whether it rearms.</field>
    </message>
    <message id="197" name="ROSFLIGHT_GNSS">
      <description>GNSS fix (telemetry).</description>
      <field type="int64_t" name="seconds">Unix time (s).</field>
      <field type="int32_t" name="nanos">Fraction of the second (ns).</field>
      <field type="uint8_t" name="fix_type">Fix kind.</field>
      <field type="uint8_t" name="num_sat">Satellites used.</field>
      <field type="double" name="lat">Latitude (deg).</field>
      <field type="double" name="lon">Longitude (deg).</field>
      <field type="float" name="height">Height above MSL (m).</field>
      <field type="float" name="vel_n">Velocity north (m/s).</field>
      <field type="float" name="vel_e">Velocity east (m/s).</field>
      <field type="float" name="vel_d">Velocity down (m/s).</field>
      <field type="float" name="h_acc">Horizontal accuracy (m).</field>
      <field type="float" name="v_acc">Vertical accuracy (m).</field>
      <field type="float" name="s_acc">Speed accuracy (m/s).</field>
      <field type="uint64_t" name="rosflight_timestamp">Firmware time of the fix (us).</field>
    </message>
    <message id="199" name="ROSFLIGHT_BATTERY_STATUS">
      <description>Battery (telemetry).</description>
      <field type="float" name="battery_voltage">Voltage (V).</field>
      <field type="float" name="battery_current">Current (A).</field>
    </message>
    <!-- Messages of the common dialect the firmware uses (same definitions as common). -->
    <message id="0" name="HEARTBEAT">
      <description>Sent once a second by the board and by flightmix.</description>
      <field type="uint8_t" name="type">Vehicle type.</field>
      <field type="uint8_t" name="autopilot">Autopilot type.</field>
      <field type="uint8_t" name="base_mode">Mode bits.</field>
      <field type="uint32_t" name="custom_mode">Autopilot-specific mode bits.</field>
      <field type="uint8_t" name="system_status">System state.</field>
      <field type="uint8_t_mavlink_version" name="mavlink_version">Dialect version.</field>
    </message>
    <message id="20" name="PARAM_REQUEST_READ">
      <description>Ask for one parameter, by index or (index -1) by name.</description>
      <field type="uint8_t" name="target_system">The board's SYS_ID.</field>
      <field type="uint8_t" name="target_component">Not checked by the board.</field>
      <field type="char[16]" name="param_id">Name; no NUL when 16 characters long.</field>
      <field type="int16_t" name="param_index">Index, or -1 to look up param_id.</field>
    </message>
    <message id="21" name="PARAM_REQUEST_LIST">
      <description>Ask for every parameter (one PARAM_VALUE per main-loop iteration).</description>
      <field type="uint8_t" name="target_system">The board's SYS_ID.</field>
      <field type="uint8_t" name="target_component">Not checked by the board.</field>
    </message>
    <message id="22" name="PARAM_VALUE">
      <description>One parameter of the board.</description>
      <field type="char[16]" name="param_id">Name; no NUL when 16 characters long.</field>
      <field type="float" name="param_value">Value; an INT32 travels as its four bytes.</field>
      <field type="uint8_t" name="param_type" enum="MAV_PARAM_TYPE">Parameter type.</field>
      <field type="uint16_t" name="param_count">Parameters on the board.</field>
      <field type="uint16_t" name="param_index">Index of this one.</field>
    </message>
    <message id="23" name="PARAM_SET">
      <description>Set one parameter (RAM only; echoed by a PARAM_VALUE when it changes).</description>
      <field type="uint8_t" name="target_system">The board's SYS_ID.</field>
      <field type="uint8_t" name="target_component">Not checked by the board.</field>
      <field type="char[16]" name="param_id">Name; no NUL when 16 characters long.</field>
      <field type="float" name="param_value">Value; an INT32 travels as its four bytes.</field>
      <field type="uint8_t" name="param_type" enum="MAV_PARAM_TYPE">Parameter type.</field>
    </message>
    <message id="31" name="ATTITUDE_QUATERNION">
      <description>Estimated attitude (telemetry).</description>
      <field type="uint32_t" name="time_boot_ms">Time since boot (ms).</field>
      <field type="float" name="q1">Quaternion w.</field>
      <field type="float" name="q2">Quaternion x.</field>
      <field type="float" name="q3">Quaternion y.</field>
      <field type="float" name="q4">Quaternion z.</field>
      <field type="float" name="rollspeed">Roll rate (rad/s).</field>
      <field type="float" name="pitchspeed">Pitch rate (rad/s).</field>
      <field type="float" name="yawspeed">Yaw rate (rad/s).</field>
    </message>
    <message id="65" name="RC_CHANNELS">
      <description>RC input (telemetry).</description>
      <field type="uint32_t" name="time_boot_ms">Time since boot (ms).</field>
      <field type="uint8_t" name="chancount">Channels received.</field>
      <field type="uint16_t" name="chan1_raw">Channel 1 (us).</field>
      <field type="uint16_t" name="chan2_raw">Channel 2 (us).</field>
      <field type="uint16_t" name="chan3_raw">Channel 3 (us).</field>
      <field type="uint16_t" name="chan4_raw">Channel 4 (us).</field>
      <field type="uint16_t" name="chan5_raw">Channel 5 (us).</field>
      <field type="uint16_t" name="chan6_raw">Channel 6 (us).</field>
      <field type="uint16_t" name="chan7_raw">Channel 7 (us).</field>
      <field type="uint16_t" name="chan8_raw">Channel 8 (us).</field>
      <field type="uint16_t" name="chan9_raw">Channel 9 (us).</field>
      <field type="uint16_t" name="chan10_raw">Channel 10 (us).</field>
      <field type="uint16_t" name="chan11_raw">Channel 11 (us).</field>
      <field type="uint16_t" name="chan12_raw">Channel 12 (us).</field>
      <field type="uint16_t" name="chan13_raw">Channel 13 (us).</field>
      <field type="uint16_t" name="chan14_raw">Channel 14 (us).</field>
      <field type="uint16_t" name="chan15_raw">Channel 15 (us).</field>
      <field type="uint16_t" name="chan16_raw">Channel 16 (us).</field>
      <field type="uint16_t" name="chan17_raw">Channel 17 (us).</field>
      <field type="uint16_t" name="chan18_raw">Channel 18 (us).</field>
      <field type="uint8_t" name="rssi">Signal strength (0-100, 255 unknown).</field>
    </message>
    <message id="111" name="TIMESYNC">
      <description>Clock synchronisation.</description>
      <field type="int64_t" name="tc1">Time stamp 1 (ns).</field>
      <field type="int64_t" name="ts1">Time stamp 2 (ns).</field>
    </message>
    <message id="253" name="STATUSTEXT">
      <description>Log text of the board.</description>
      <field type="uint8_t" name="severity">Severity (2 critical, 3 error, 4 warning, 6 info).</field>
      <field type="char[50]" name="text">Text; no NUL when 50 characters long.</field>
    </message>
  </messages>
</mavlink>
