<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS defaults for the suite's nodes (auv_common/fastdds.py). Loaded only when
     FASTRTPS_DEFAULT_PROFILES_FILE is not set.
     Writers (docs/reliability.md #15): a reliable writer repairs what a reader missed (a full
     shared-memory port under load) and learns of acknowledgements on its heartbeat: Fast DDS's
     default period is 3 s, here 50 ms.
     Participants (docs/reliability.md #37): Fast DDS 2.14 sends a new participant's first
     announcement before that participant listens, so the replies of the peers already running
     can be dropped; they reply once, and the newcomer then learns of them only at their next
     periodic announcement: Fast DDS's default period is 3 s (a run's sim waited 3-4 s more),
     here 0.5 s. The lease (how long a silent peer stays alive) keeps its default, 20 s. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
    <data_writer profile_name="auv_suite_writer" is_default_profile="true">
        <times>
            <heartbeatPeriod>
                <sec>0</sec>
                <nanosec>50000000</nanosec>
            </heartbeatPeriod>
        </times>
    </data_writer>
    <participant profile_name="auv_suite_participant" is_default_profile="true">
        <rtps>
            <builtin>
                <discovery_config>
                    <leaseAnnouncement>
                        <sec>0</sec>
                        <nanosec>500000000</nanosec>
                    </leaseAnnouncement>
                </discovery_config>
            </builtin>
        </rtps>
    </participant>
</profiles>
