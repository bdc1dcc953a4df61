// The check behind unit.lcmtypes_java: lcm-spy finds a channel's type by
// the fingerprint at the start of each message, looking it up in an
// lcm.spy.LCMTypeDatabase built from the classpath. With the reconf types
// jar on the classpath, each of the four types must be found that way, and
// a decision must survive an encode and decode. Exits 1 with a line on
// stderr otherwise.
import java.io.ByteArrayOutputStream;
import java.io.DataInputStream;
import java.io.DataOutputStream;
import java.io.ByteArrayInputStream;
import java.lang.reflect.Field;

public class SpyTypes {
  public static void main(String[] args) throws Exception {
    lcm.spy.LCMTypeDatabase db = new lcm.spy.LCMTypeDatabase();
    String[] names = {"reconf.health_estimate_t", "reconf.mission_t", "reconf.decision_t",
                      "reconf.status_t", "reconf.advice_t"};
    for (String name : names) {
      Class<?> c = Class.forName(name);
      Field f = c.getField("LCM_FINGERPRINT");
      long fingerprint = f.getLong(null);
      if (db.getClassByFingerprint(fingerprint) != c) {
        System.err.println("SpyTypes: lcm-spy's type database does not find " + name);
        System.exit(1);
      }
    }
    reconf.decision_t d = new reconf.decision_t();
    d.mission_id = "m";
    d.configuration = 3;
    d.configuration_name = "E2/M1";
    d.unit_count = 2;
    d.unit_on = new byte[] {0, 1};
    d.plan_steps = 1;
    d.plan_configuration = new short[] {3};
    d.plan_risk = new double[] {0.25};
    d.status_text = "planned";
    ByteArrayOutputStream bytes = new ByteArrayOutputStream();
    d.encode(new DataOutputStream(bytes));
    reconf.decision_t back = new reconf.decision_t(
        new DataInputStream(new ByteArrayInputStream(bytes.toByteArray())));
    if (back.configuration != 3 || !back.configuration_name.equals("E2/M1")
        || back.plan_risk[0] != 0.25) {
      System.err.println("SpyTypes: a decision does not survive encode and decode");
      System.exit(1);
    }
    System.out.println("SpyTypes: lcm-spy finds the " + names.length + " reconf types");
  }
}
