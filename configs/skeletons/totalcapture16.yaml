# The 16 joints of Total Capture as the paper uses them (Fig. 3c), pelvis root.
# Joint order is the order below; group = the paper's table column (other = "Others").
# Each IMU limb measures the world direction of child − parent.
name: totalcapture16
joints:
  - {name: root, group: other}
  - {name: rhip, parent: root, group: hip}
  - {name: rkne, parent: rhip, group: knee}
  - {name: rank, parent: rkne, group: ankle}
  - {name: lhip, parent: root, group: hip}
  - {name: lkne, parent: lhip, group: knee}
  - {name: lank, parent: lkne, group: ankle}
  - {name: belly, parent: root, group: other}
  - {name: neck, parent: belly, group: other}
  - {name: nose, parent: neck, group: other}
  - {name: lsho, parent: neck, group: shoulder}
  - {name: lelb, parent: lsho, group: elbow}
  - {name: lwri, parent: lelb, group: wrist}
  - {name: rsho, parent: neck, group: shoulder}
  - {name: relb, parent: rsho, group: elbow}
  - {name: rwri, parent: relb, group: wrist}
imu_limbs:
  - {parent: rhip, child: rkne}
  - {parent: rkne, child: rank}
  - {parent: lhip, child: lkne}
  - {parent: lkne, child: lank}
  - {parent: lsho, child: lelb}
  - {parent: lelb, child: lwri}
  - {parent: rsho, child: relb}
  - {parent: relb, child: rwri}
