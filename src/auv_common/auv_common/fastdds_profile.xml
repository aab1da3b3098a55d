<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS defaults for the suite's nodes (auv_common/fastdds.py, docs/reliability.md #15).
     Loaded only when FASTRTPS_DEFAULT_PROFILES_FILE is not set. A reliable writer repairs what
     a reader missed (a full shared-memory port under load) and learns of acknowledgements on
     its heartbeat: Fast DDS's default period is 3 s, here 50 ms. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
    <data_writer profile_name="auv_suite_writer" is_default_profile="true">
        <times>
            <heartbeatPeriod>
                <sec>0</sec>
                <nanosec>50000000</nanosec>
            </heartbeatPeriod>
        </times>
    </data_writer>
</profiles>
