package org.skillkg.neo4j;

import java.nio.charset.StandardCharsets;
import java.util.Map;
import org.neo4j.dbms.api.DatabaseManagementService;
import org.neo4j.graphdb.GraphDatabaseService;
import org.neo4j.graphdb.Label;
import org.neo4j.graphdb.Node;
import org.neo4j.graphdb.Transaction;
import org.neo4j.server.security.FormatException;
import org.neo4j.server.security.SecureHasher;
import org.neo4j.server.security.SystemGraphCredential;

/**
 * Makes the user of the launcher exist with the given password, through the system database.
 *
 * <p>Embedded transactions run with full rights, so {@code CREATE USER} / {@code ALTER USER} work
 * without logging in. This covers a store that already started with another password, and a user
 * other than {@code neo4j}. The stored credential is checked first (a read of the system graph,
 * no Cypher), because compiling the first administration command costs seconds on a cold JVM and
 * a restart with the same password is the common case.
 */
final class Users {
    private static final Label USER = Label.label("User");

    private Users() {}

    static void ensure(DatabaseManagementService dbms, String user, String password) {
        GraphDatabaseService system = dbms.database("system");
        if (hasPassword(system, user, password)) {
            return;
        }
        String quoted = "`" + user.replace("`", "``") + "`";
        Map<String, Object> params = Map.of("password", password);
        system.executeTransactionally(
                "CREATE USER " + quoted + " IF NOT EXISTS SET PASSWORD $password CHANGE NOT REQUIRED",
                params);
        if (!hasPassword(system, user, password)) {
            system.executeTransactionally(
                    "ALTER USER " + quoted + " SET PASSWORD $password CHANGE NOT REQUIRED", params);
        }
        Launcher.log("password of user '" + user + "' set");
    }

    /** Whether {@code user} exists, needs no password change and has {@code password}. */
    private static boolean hasPassword(GraphDatabaseService system, String user, String password) {
        try (Transaction tx = system.beginTx()) {
            Node node = tx.findNode(USER, "name", user);
            if (node == null
                    || Boolean.TRUE.equals(node.getProperty("passwordChangeRequired", false))) {
                return false;
            }
            Object stored = node.getProperty("credentials", null);
            if (!(stored instanceof String serialized)) {
                return false;
            }
            return SystemGraphCredential.deserialize(serialized, new SecureHasher())
                    .matchesPassword(password.getBytes(StandardCharsets.UTF_8));
        } catch (FormatException e) {
            return false;
        }
    }
}
