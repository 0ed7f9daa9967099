# navcal recording (docs/camera.md)
navcal_version: "0.1.0"
camera: "simulated 640x480"
scenario: "quick"
simulated: true
width_px: 640
height_px: 480
fps: 25
video: "video.mkv"  # lossless, 8-bit grey
video_codec: "ffvhuff"
odometry_left_radius_m: "0.0325"
odometry_right_radius_m: "0.0325"
odometry_track_m: "0.157"
odometry_counts_per_rev: "200"
finished: true
frames: 351
