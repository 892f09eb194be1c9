uwb: {enabled: false}
lidar: {time_policy: uniform, scan_period: 0.05}
