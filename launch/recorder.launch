<!-- rosbag record into dir/name, making dir first (rosbag does not). Included by the launch files
     whose record:=true asks for a bag: a recorder that fails ends the launch. -->
<launch>
  <arg name="dir" doc="directory of the bag (made if missing)"/>
  <arg name="name" doc="file name of the bag"/>
  <arg name="topics" doc="rosbag record's topic arguments (-e 'REGEX' or topic names)"/>
  <node pkg="rosbag" type="record" name="recorder" required="true"
        launch-prefix="bash -c 'mkdir -p &quot;$(arg dir)&quot; &amp;&amp; exec &quot;$0&quot; &quot;$@&quot;'"
        args="-O $(arg dir)/$(arg name) $(arg topics)"/>
</launch>
