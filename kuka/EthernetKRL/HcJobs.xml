<!-- hybridcell motion channel: the host sends motion jobs, the controller answers with status
     lines (grammar: hw_adapters/motion/include/hybridcell/hw/motion_job.hpp).
     Written for KSS 8.3 with KUKA.EthernetKRL 2.2; not executed in this repository.
     Copy to C:\KRC\ROBOTER\Config\User\Common\EthernetKRL\HcJobs.xml (docs/kuka-deployment.md).
     kuka_sim reads this same file (port, BUFFSIZE, BUFFERING, element paths), and the test
     kuka_package_test checks every path the host's codec uses is declared here and used by
     the KRL in kuka/KRC. -->
<ETHERNETKRL>
  <CONFIGURATION>
    <EXTERNAL>
      <TYPE>Client</TYPE>                 <!-- the host connects; the controller is the server -->
    </EXTERNAL>
    <INTERNAL>
      <ENVIRONMENT>Submit</ENVIRONMENT>   <!-- opened and read by the submit interpreter (HC_SPS) -->
      <!-- Values held per element path until KRL reads them. HC_SPS reads a job into the ring
           only while the ring has room for the largest job (256 points), so up to two
           256-point jobs (or three of the 135-point jobs measured) wait here: 512, EKI's maximum. -->
      <BUFFERING Mode="FIFO" Limit="512"/>
      <!-- Bytes of one message not yet parsed: measured jobs are up to 19.6 kB, a 256-point
           job with full-precision numbers ~46 kB. 65534 is EKI's maximum. -->
      <BUFFSIZE Limit="65534"/>
      <ALIVE Set_Flag="64"/>              <!-- $FLAG[64]: the host is connected -->
      <IP>192.168.10.30</IP>               <!-- the controller's KLI address = jet_engine_hw.json "motion" -->
      <PORT>54600</PORT>                  <!-- EKI server ports are 54600..54615 -->
      <PROTOCOL>TCP</PROTOCOL>
    </INTERNAL>
  </CONFIGURATION>
  <RECEIVE>
    <XML>
      <ELEMENT Tag="Job/@id" Type="INT"/>
      <ELEMENT Tag="Job/@type" Type="STRING"/>
      <ELEMENT Tag="Job/@part" Type="STRING"/>
      <ELEMENT Tag="Job/@n" Type="INT"/>              <!-- Points in this job (splits the FIFOs) -->
      <ELEMENT Tag="Job/Point/@q" Type="STRING"/>     <!-- "a1 a2 a3 a4 a5 a6", rad -->
      <ELEMENT Tag="Job/Point/@speed" Type="REAL"/>   <!-- (0, 1] of each axis' maximum -->
      <ELEMENT Tag="Job" Set_Flag="65"/>              <!-- $FLAG[65]: a complete job arrived -->
    </XML>
  </RECEIVE>
  <SEND>
    <XML>
      <ELEMENT Tag="Status/@job"/>
      <ELEMENT Tag="Status/@state"/>
      <ELEMENT Tag="Status/@gripper"/>
      <ELEMENT Tag="Status/@q"/>
      <ELEMENT Tag="Status/@msg"/>
    </XML>
  </SEND>
</ETHERNETKRL>
