  # The user qrecoverd and the group qrecover (the command socket's) before anything uses them.
  systemd-sysusers qrecover.conf
  # The IMU's spidev node to qrecoverd now, not only at the next boot.
  if [ -d /run/udev ]; then
    udevadm control --reload-rules >/dev/null 2>&1 || true
    udevadm trigger --subsystem-match=spidev --action=change >/dev/null 2>&1 || true
  fi
  # The real-time loop's kernel settings now (systemd-sysctl applies them at every boot).
  if [ -d /run/systemd/system ]; then
    /lib/systemd/systemd-sysctl /usr/lib/sysctl.d/60-qrecoverd.conf >/dev/null 2>&1 || true
  fi
